#pragma once
// What every contact law sees of one contact, and the history it keeps.
//
// Conventions (SPEC "Units and conventions"): n is the unit normal from body i to body j; the relative
// velocity is that of j's surface point relative to i's; a positive normal force is a repulsion. A wall
// plays body j with infinite mass and inertia (inv_m_j = inv_I_j = 0, r_j = infinite so r* = r_i).
#include "agglofit/engine/vec.h"

namespace agglofit::engine {

struct ContactGeometry {
  Vec3 n;            // unit normal, i -> j
  double delta;      // normal overlap [m], > 0 while touching
  Vec3 v_rel;        // velocity of j's contact point relative to i's [m/s]
  Vec3 w_rel;        // w_i - w_j [rad/s], for rolling resistance
  double r_i, r_j;   // lever arms from the centres to the contact point [m]; r_j = 0 for a wall
  double r_eff;      // equivalent radius r* = ri rj/(ri+rj) [m] (r_i for a wall)
  double m_eff;      // equivalent mass m* = mi mj/(mi+mj) [kg] (m_i for a wall)
  double inv_I_i, inv_I_j;  // inverse moments of inertia [1/(kg m^2)]
  double dt;         // time step [s]
};

// History of a particle-particle or particle-wall contact; erased when the bodies separate.
struct ContactHistory {
  double delta_n0 = 0.0;      // plastic overlap: the overlap at which the unloading force is zero [m]
  Vec3 xi = Vec3::Zero();     // elastic tangential spring elongation, kept in the contact plane [m]
};

// A history that is not zero: a contact (or its plastic memory) to carry over a list rebuild. A zero
// history is indistinguishable from a new contact.
inline bool IsLive(const ContactHistory& h) {
  return h.delta_n0 != 0.0 || h.xi.x() != 0.0 || h.xi.y() != 0.0 || h.xi.z() != 0.0;
}

// Force and torques of one contact. The force on i is -force_on_j.
struct ContactResult {
  Vec3 force_on_j = Vec3::Zero();
  Vec3 torque_i = Vec3::Zero();
  Vec3 torque_j = Vec3::Zero();
};

}  // namespace agglofit::engine
