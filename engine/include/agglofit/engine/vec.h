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

}  // namespace agglofit::engine
