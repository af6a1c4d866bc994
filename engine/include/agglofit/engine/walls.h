#pragma once
// Rigid walls with a prescribed velocity: planes (piston, platens, die bottom) and the inside of a
// cylinder (the die). A wall acts on a sphere through the particle-wall contact law (the particle law
// with r* = r, m* = m, the wall friction and no adhesion) and reports the total force the particles
// exert on it. A cylinder can also widen (the die releasing the tablet). Removing a wall just
// deactivates it.
#include <cstdint>
#include <string>
#include <vector>

#include "agglofit/engine/laws/contact_geometry.h"

namespace agglofit::engine {

enum class WallShape : std::uint8_t { kPlane = 0, kCylinder = 1 };

struct Wall {
  std::string name;
  WallShape shape = WallShape::kPlane;
  Vec3 point = Vec3::Zero();          // a point of the plane, or of the cylinder axis [m]
  Vec3 normal = Vec3::UnitZ();        // plane: unit normal towards the particles; cylinder: unit axis
  double radius = 0.0;                // cylinder radius [m]; particles stay inside
  Vec3 velocity = Vec3::Zero();       // prescribed [m/s]
  double radial_speed = 0.0;          // cylinder: prescribed growth of the radius [m/s]
  bool active = true;
  Vec3 force = Vec3::Zero();          // force of the particles on the wall in the last step [N]
  std::vector<ContactHistory> history;  // per particle; empty once the wall is removed

  static Wall Plane(std::string name, const Vec3& point, const Vec3& normal);
  static Wall Cylinder(std::string name, const Vec3& axis_point, const Vec3& axis, double radius);
};

// Overlap of a sphere (x, r) with the wall and the unit normal from the sphere towards the wall.
// Returns false when they do not touch.
bool WallOverlap(const Wall& w, const Vec3& x, double r, double& delta, Vec3& n);

}  // namespace agglofit::engine
