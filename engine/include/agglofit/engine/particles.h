#pragma once
// Spheres as a structure of arrays, grouped by the loops that read them: where a sphere is (centre
// and radius: the grid and the contact geometry), how it moves (velocities with the inverse mass and
// inertia: the kernels and the integrator), what acts on it (force and torque: written by the force
// loops). A contact kernel touching particle j thus loads three records, not eight separate arrays.
#include <cstdint>
#include <vector>

#include "agglofit/engine/vec.h"

namespace agglofit::engine {

struct Placement {
  Vec3 x;    // centre [m]
  double r;  // radius [m]
};

struct Motion {
  Vec3 v;        // velocity [m/s]
  double inv_m;  // 1/m [1/kg]
  Vec3 w;        // angular velocity [rad/s]
  double inv_I;  // 1/(2/5 m r^2) [1/(kg m^2)]
};

struct Load {
  Vec3 f;  // force of the last evaluation [N]
  Vec3 t;  // torque of the last evaluation [N m]
};

struct Particles {
  std::vector<Placement> place;
  std::vector<Motion> motion;
  std::vector<Load> load;
  std::vector<double> mass;       // [kg]
  std::vector<std::int64_t> id;   // stable identifier, unchanged when particles are re-ordered

  std::size_t size() const { return place.size(); }
  Vec3& x(std::size_t i) { return place[i].x; }
  const Vec3& x(std::size_t i) const { return place[i].x; }
  double r(std::size_t i) const { return place[i].r; }
  Vec3& v(std::size_t i) { return motion[i].v; }
  const Vec3& v(std::size_t i) const { return motion[i].v; }
  Vec3& w(std::size_t i) { return motion[i].w; }
  const Vec3& w(std::size_t i) const { return motion[i].w; }
  double inv_m(std::size_t i) const { return motion[i].inv_m; }
  double inv_I(std::size_t i) const { return motion[i].inv_I; }
  double m(std::size_t i) const { return mass[i]; }
  double TotalMass() const;
  Vec3& f(std::size_t i) { return load[i].f; }
  const Vec3& f(std::size_t i) const { return load[i].f; }
  Vec3& t(std::size_t i) { return load[i].t; }
  const Vec3& t(std::size_t i) const { return load[i].t; }

  std::vector<Vec3> Positions() const;
  std::vector<double> Radii() const;

  // Room for n spheres: the arrays are sized once (re-ordering them later is done in place and
  // keeps their storage, so storage grown by doubling would stay up to half unused).
  void Reserve(std::size_t n);
  // Adds a solid sphere of the given density at rest.
  void Add(const Vec3& position, double radius, double density, std::int64_t identifier);
  // Re-orders every array: new index k holds the particle formerly at order[k] (an order of size()
  // elements must be a permutation; it is applied in place); an order shorter than size() keeps
  // only the particles it names.
  void Permute(const std::vector<std::uint32_t>& order);
};

}  // namespace agglofit::engine
