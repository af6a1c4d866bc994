#pragma once
// Small many-body scenarios shared by the conservation, determinism and checkpoint tests.
#include "agglofit/engine/packing.h"
#include "test_util.h"

namespace agglofit::testing {

// A loose random cloud in a periodic cube with random velocities: many collisions, no walls.
inline State PeriodicCloud(std::size_t n, std::uint64_t seed) {
  Rng rng(seed);
  State s = LoosePeriodicPacking(Material{}, n, 0.35, rng);
  for (std::size_t i = 0; i < n; ++i)
    s.particles.v(i) = Vec3(rng.Uniform(-0.02, 0.02), rng.Uniform(-0.02, 0.02), rng.Uniform(-0.02, 0.02));
  return s;
}

// Particles in a small die (cylinder + floor) under a descending piston: walls, gravity, adhesion,
// friction, rolling, rebuilds and particle re-ordering all take part.
struct DieScenario {
  Model model;
  State state;
  std::size_t piston = 0;
};

inline DieScenario SmallDie(std::size_t n, std::uint64_t seed) {
  DieScenario d;
  d.model = ModelFrom({{"neighbour", {{"reorder_every_builds", 1}}}});
  Rng rng(seed);
  const std::vector<double> radii = SampleRadii({}, n, rng);
  double solid = 0.0;
  for (double r : radii) solid += 4.0 / 3.0 * kPi * r * r * r;
  const double radius = 0.2e-3;
  const double height = solid / 0.30 / (kPi * radius * radius);
  InsertionRegion region;
  region.lo = Vec3(-radius, -radius, 0.0);
  region.hi = Vec3(radius, radius, height);
  region.cylinder = true;
  const std::vector<Vec3> pos = RandomSequentialAddition(radii, region, rng);
  for (std::size_t i = 0; i < n; ++i) d.state.particles.Add(pos[i], radii[i], 1540.0 * 1e6, static_cast<std::int64_t>(i));
  d.state.walls.push_back(Wall::Cylinder("die", Vec3::Zero(), Vec3::UnitZ(), radius));
  d.state.walls.push_back(Wall::Plane("floor", Vec3::Zero(), Vec3::UnitZ()));
  Wall piston = Wall::Plane("piston", Vec3(0, 0, height), -Vec3::UnitZ());
  piston.velocity = Vec3(0, 0, -0.05);  // fast: 1500 steps bring the packing to contact
  d.state.walls.push_back(piston);
  d.piston = 2;
  return d;
}

}  // namespace agglofit::testing
