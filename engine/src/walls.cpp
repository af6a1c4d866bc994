#include "agglofit/engine/walls.h"

#include <cmath>

namespace agglofit::engine {

Wall Wall::Plane(std::string name, const Vec3& point, const Vec3& normal) {
  Wall w;
  w.name = std::move(name);
  w.shape = WallShape::kPlane;
  w.point = point;
  w.normal = normal.normalized();
  return w;
}

Wall Wall::Cylinder(std::string name, const Vec3& axis_point, const Vec3& axis, double radius) {
  Wall w;
  w.name = std::move(name);
  w.shape = WallShape::kCylinder;
  w.point = axis_point;
  w.normal = axis.normalized();
  w.radius = radius;
  return w;
}

bool WallOverlap(const Wall& w, const Vec3& x, double r, double& delta, Vec3& n) {
  if (w.shape == WallShape::kPlane) {
    const double gap = (x - w.point).dot(w.normal);
    delta = r - gap;
    n = -w.normal;
    return delta > 0.0;
  }
  Vec3 radial = x - w.point;
  radial -= radial.dot(w.normal) * w.normal;
  const double rho = radial.norm();
  delta = rho + r - w.radius;
  if (delta <= 0.0 || rho == 0.0) return false;
  n = radial / rho;
  return true;
}

}  // namespace agglofit::engine
