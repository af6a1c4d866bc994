#pragma once
// Small geometric vocabulary shared by every engine header.
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products
#include <cstdint>

// Contact kernels are small and called once per contact per step: inline them into the force loop.
#define AGGLOFIT_KERNEL inline __attribute__((always_inline))

namespace agglofit::engine {

using Vec3 = Eigen::Vector3d;
static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 is stored and checkpointed as 3 packed doubles");

inline constexpr double kPi = 3.14159265358979323846;

// Removes the component of `v` along the unit vector `n` and restores its former length, so a stored
// tangential quantity (spring elongation, bond shear force) follows the rotation of the contact plane
// without gaining or losing magnitude. When the removed part is below 1e-8 of |v| the length changes
// by less than one rounding unit and the rescaling is skipped (the common case of a slowly turning
// contact, and bit-identical to rescaling there).
AGGLOFIT_KERNEL void RotateIntoPlane(Vec3& v, const Vec3& n) {
  const double vn = v.dot(n);
  if (vn == 0.0) return;
  const double old_norm2 = v.squaredNorm();
  v -= vn * n;
  if (vn * vn <= 1e-16 * old_norm2) return;
  const double new_norm2 = v.squaredNorm();
  if (new_norm2 > 0.0) v *= std::sqrt(old_norm2 / new_norm2);
}

}  // namespace agglofit::engine
