#include "agglofit/engine/vtk_writer.h"

#include <fstream>
#include <stdexcept>

namespace agglofit::engine {

namespace {

std::ofstream Open(const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot open for writing");
  out.precision(9);
  return out;
}

void VectorArray(std::ofstream& out, const char* name, const std::vector<Vec3>& a) {
  out << "<DataArray type=\"Float64\" Name=\"" << name << "\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const Vec3& v : a) out << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  out << "</DataArray>\n";
}

}  // namespace

void WriteVtkSnapshot(const std::string& stem, const State& s) {
  const Particles& p = s.particles;
  const std::size_t n = p.size();
  {
    std::ofstream out = Open(stem + "_particles.vtp");
    out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
        << "<PolyData>\n<Piece NumberOfPoints=\"" << n << "\" NumberOfVerts=\"" << n
        << "\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n<Points>\n";
    VectorArray(out, "position", p.Positions());
    out << "</Points>\n<PointData Scalars=\"radius\" Vectors=\"velocity\">\n"
        << "<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
    for (double r : p.Radii()) out << r << '\n';
    out << "</DataArray>\n<DataArray type=\"Int64\" Name=\"id\" format=\"ascii\">\n";
    for (auto id : p.id) out << id << '\n';
    out << "</DataArray>\n";
    std::vector<Vec3> v(n), f(n);
    for (std::size_t i = 0; i < n; ++i) {
      v[i] = p.v(i);
      f[i] = p.f(i);
    }
    VectorArray(out, "velocity", v);
    VectorArray(out, "force", f);
    out << "</PointData>\n<Verts>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i) out << i << '\n';
    out << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i) out << i + 1 << '\n';
    out << "</DataArray>\n</Verts>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  }
  const Bonds& b = s.bonds;
  if (!b.formed) return;
  std::ofstream out = Open(stem + "_bonds.vtp");
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      << "<PolyData>\n<Piece NumberOfPoints=\"" << n << "\" NumberOfVerts=\"0\" NumberOfLines=\"" << b.size()
      << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n<Points>\n";
  VectorArray(out, "position", p.Positions());
  out << "</Points>\n<CellData Scalars=\"intact\">\n<DataArray type=\"UInt8\" Name=\"intact\" format=\"ascii\">\n";
  for (auto v : b.intact) out << static_cast<int>(v) << '\n';
  out << "</DataArray>\n<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
  for (const ParallelBondState& st : b.state) out << st.rb << '\n';
  out << "</DataArray>\n</CellData>\n<Lines>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < b.size(); ++k) out << b.first[k] << ' ' << b.second[k] << '\n';
  out << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < b.size(); ++k) out << 2 * (k + 1) << '\n';
  out << "</DataArray>\n</Lines>\n</Piece>\n</PolyData>\n</VTKFile>\n";
}

}  // namespace agglofit::engine
