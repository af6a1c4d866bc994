#include "agglofit/engine/lammps_data.h"

#include <fstream>
#include <sstream>
#include <unordered_map>

namespace agglofit::engine {

namespace {

std::string StripComment(const std::string& line) {
  const auto hash = line.find('#');
  std::string s = hash == std::string::npos ? line : line.substr(0, hash);
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

}  // namespace

State ReadLammpsData(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw DataFileError(path + ": cannot open LAMMPS data file");
  auto fail = [&](std::size_t line, const std::string& what) {
    throw DataFileError(path + ":" + std::to_string(line) + ": " + what);
  };
  State s;
  s.domain.periodic = {true, true, true};
  std::size_t n_atoms = 0, line_no = 0;
  bool have_box[3] = {false, false, false};
  std::string line, section;
  std::getline(in, line);  // the first line is a title
  ++line_no;
  struct Atom {
    double d, rho;
    Vec3 x;
  };
  std::vector<std::pair<std::int64_t, Atom>> atoms;
  std::unordered_map<std::int64_t, std::pair<Vec3, Vec3>> velocities;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = StripComment(line);
    if (t.empty()) continue;
    std::istringstream ls(t);
    if (t == "Atoms" || t == "Velocities" || t == "Masses" || t == "Pair Coeffs" || t == "Bonds") {
      section = t;
      continue;
    }
    if (section.empty()) {
      double a, b;
      std::string k1, k2;
      if (t.find("atoms") != std::string::npos) {
        ls >> n_atoms;
        if (!ls) fail(line_no, "expected '<count> atoms', got '" + t + "'");
      } else if ((ls >> a >> b >> k1 >> k2) && k1.size() == 3 && k1[1] == 'l' && k1[2] == 'o') {
        const int axis = k1[0] - 'x';
        if (axis < 0 || axis > 2) fail(line_no, "unknown box line '" + t + "'");
        if (!(b > a)) fail(line_no, "box upper bound must exceed the lower bound, got '" + t + "'");
        s.domain.lo[axis] = a;
        s.domain.hi[axis] = b;
        have_box[axis] = true;
      }
      continue;
    }
    if (section == "Atoms") {
      std::int64_t id;
      int type;
      Atom a;
      if (!(ls >> id >> type >> a.d >> a.rho >> a.x(0) >> a.x(1) >> a.x(2)))
        fail(line_no, "expected 'id type diameter density x y z' (atom_style sphere), got '" + t + "'");
      if (!(a.d > 0)) fail(line_no, "diameter must be positive [m], got " + std::to_string(a.d));
      if (!(a.rho > 0)) fail(line_no, "density must be positive [kg/m^3], got " + std::to_string(a.rho));
      atoms.push_back({id, a});
    } else if (section == "Velocities") {
      std::int64_t id;
      Vec3 v, w;
      if (!(ls >> id >> v[0] >> v[1] >> v[2] >> w[0] >> w[1] >> w[2]))
        fail(line_no, "expected 'id vx vy vz wx wy wz', got '" + t + "'");
      velocities[id] = {v, w};
    }
  }
  for (int a = 0; a < 3; ++a)
    if (!have_box[a]) fail(line_no, std::string("missing the '") + char('x' + a) + "lo " + char('x' + a) + "hi' box line");
  if (atoms.size() != n_atoms)
    fail(line_no, "header declares " + std::to_string(n_atoms) + " atoms, the Atoms section has " +
                      std::to_string(atoms.size()));
  s.particles.Reserve(atoms.size());
  for (const auto& [id, a] : atoms) {
    s.particles.Add(a.x, 0.5 * a.d, a.rho, id);
    if (auto it = velocities.find(id); it != velocities.end()) {
      s.particles.motion.back().v = it->second.first;
      s.particles.motion.back().w = it->second.second;
    }
  }
  return s;
}

}  // namespace agglofit::engine
