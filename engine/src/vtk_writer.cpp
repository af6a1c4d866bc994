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

template <class Get>
void VectorArray(std::ofstream& out, const char* name, std::size_t n, Get get) {
  out << "<DataArray type=\"Float64\" Name=\"" << name << "\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 v = get(i);
    out << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  }
  out << "</DataArray>\n";
}

// The state and a snapshot of it, seen alike by the writer (so that a state is written without
// a copy of it).
struct StateView {
  const State& s;
  std::size_t size() const { return s.particles.size(); }
  Vec3 x(std::size_t i) const { return s.particles.x(i); }
  Vec3 v(std::size_t i) const { return s.particles.v(i); }
  Vec3 f(std::size_t i) const { return s.particles.f(i); }
  double r(std::size_t i) const { return s.particles.r(i); }
  std::int64_t id(std::size_t i) const { return s.particles.id[i]; }
  bool bonds_formed() const { return s.bonds.formed; }
  std::size_t bonds() const { return s.bonds.size(); }
  std::uint32_t first(std::size_t k) const { return s.bonds.first[k]; }
  std::uint32_t second(std::size_t k) const { return s.bonds.second[k]; }
  int intact(std::size_t k) const { return s.bonds.intact[k]; }
  double rb(std::size_t k) const { return s.bonds.state[k].rb; }
};
struct SnapshotView {
  const Snapshot& s;
  std::size_t size() const { return s.position.size(); }
  Vec3 x(std::size_t i) const { return s.position[i]; }
  Vec3 v(std::size_t i) const { return s.velocity[i]; }
  Vec3 f(std::size_t i) const { return s.force[i]; }
  double r(std::size_t i) const { return s.radius[i]; }
  std::int64_t id(std::size_t i) const { return s.id[i]; }
  bool bonds_formed() const { return s.bonds_formed; }
  std::size_t bonds() const { return s.bond_first.size(); }
  std::uint32_t first(std::size_t k) const { return s.bond_first[k]; }
  std::uint32_t second(std::size_t k) const { return s.bond_second[k]; }
  int intact(std::size_t k) const { return s.bond_intact[k]; }
  double rb(std::size_t k) const { return s.bond_radius[k]; }
};

template <class View>
void Write(const std::string& stem, const View& s) {
  const std::size_t n = s.size();
  auto x = [&](std::size_t i) { return s.x(i); };
  {
    std::ofstream out = Open(stem + "_particles.vtp");
    out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
        << "<PolyData>\n<Piece NumberOfPoints=\"" << n << "\" NumberOfVerts=\"" << n
        << "\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n<Points>\n";
    VectorArray(out, "position", n, x);
    out << "</Points>\n<PointData Scalars=\"radius\" Vectors=\"velocity\">\n"
        << "<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i) out << s.r(i) << '\n';
    out << "</DataArray>\n<DataArray type=\"Int64\" Name=\"id\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i) out << s.id(i) << '\n';
    out << "</DataArray>\n";
    VectorArray(out, "velocity", n, [&](std::size_t i) { return s.v(i); });
    VectorArray(out, "force", n, [&](std::size_t i) { return s.f(i); });
    out << "</PointData>\n<Verts>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i) out << i << '\n';
    out << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i) out << i + 1 << '\n';
    out << "</DataArray>\n</Verts>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  }
  if (!s.bonds_formed()) return;
  const std::size_t bonds = s.bonds();
  std::ofstream out = Open(stem + "_bonds.vtp");
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      << "<PolyData>\n<Piece NumberOfPoints=\"" << n << "\" NumberOfVerts=\"0\" NumberOfLines=\"" << bonds
      << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n<Points>\n";
  VectorArray(out, "position", n, x);
  out << "</Points>\n<CellData Scalars=\"intact\">\n<DataArray type=\"UInt8\" Name=\"intact\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < bonds; ++k) out << s.intact(k) << '\n';
  out << "</DataArray>\n<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < bonds; ++k) out << s.rb(k) << '\n';
  out << "</DataArray>\n</CellData>\n<Lines>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < bonds; ++k) out << s.first(k) << ' ' << s.second(k) << '\n';
  out << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < bonds; ++k) out << 2 * (k + 1) << '\n';
  out << "</DataArray>\n</Lines>\n</Piece>\n</PolyData>\n</VTKFile>\n";
}

}  // namespace

void TakeSnapshot(const State& s, Snapshot& into) {
  const Particles& p = s.particles;
  const std::size_t n = p.size();
  into.position.resize(n);
  into.velocity.resize(n);
  into.force.resize(n);
  into.radius.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    into.position[i] = p.x(i);
    into.velocity[i] = p.v(i);
    into.force[i] = p.f(i);
    into.radius[i] = p.r(i);
  }
  into.id = p.id;
  const Bonds& b = s.bonds;
  into.bonds_formed = b.formed;
  into.bond_first = b.first;
  into.bond_second = b.second;
  into.bond_intact = b.intact;
  into.bond_radius.resize(b.size());
  for (std::size_t k = 0; k < b.size(); ++k) into.bond_radius[k] = b.state[k].rb;
  into.walls.resize(s.walls.size());
  for (std::size_t w = 0; w < s.walls.size(); ++w) into.walls[w] = {s.walls[w].name, s.walls[w].force};
}

void WriteVtkSnapshot(const std::string& stem, const State& state) { Write(stem, StateView{state}); }

void WriteVtkSnapshot(const std::string& stem, const Snapshot& snapshot) { Write(stem, SnapshotView{snapshot}); }

}  // namespace agglofit::engine
