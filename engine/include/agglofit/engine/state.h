#pragma once
// The mutable part of a simulation: particles, box, walls, contacts, bonds, clock.
#include <cstdint>
#include <vector>

#include "agglofit/engine/bonds.h"
#include "agglofit/engine/domain.h"
#include "agglofit/engine/neighbour_list.h"
#include "agglofit/engine/particles.h"
#include "agglofit/engine/walls.h"

namespace agglofit::engine {

struct State {
  Particles particles;
  Domain domain;
  std::vector<Wall> walls;
  PairList pairs;
  Bonds bonds;
  std::vector<Vec3> x_at_build;  // positions when the neighbour list was built
  std::uint64_t list_builds = 0;
  std::int64_t steps_since_build = 0;
  double time = 0.0;
  std::int64_t step = 0;
  bool forces_valid = false;  // f and t hold the forces of the current positions
};

}  // namespace agglofit::engine
