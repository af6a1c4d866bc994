#pragma once
// The simulation box: each axis is either periodic over [lo, hi) or open (walls, if any, confine it).
#include <array>

#include "agglofit/engine/vec.h"

namespace agglofit::engine {

struct Domain {
  Vec3 lo = Vec3::Zero();
  Vec3 hi = Vec3::Zero();
  std::array<bool, 3> periodic{false, false, false};

  Vec3 Length() const { return hi - lo; }
  bool AnyPeriodic() const { return periodic[0] || periodic[1] || periodic[2]; }
};

}  // namespace agglofit::engine
