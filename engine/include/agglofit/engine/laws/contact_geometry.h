#pragma once
// What every contact law sees of one contact, and the history it keeps.
//
// Conventions (SPEC "Units and conventions"): n is the unit normal from body i to body j; the relative
// velocity is that of j's surface point relative to i's; a positive normal force is a repulsion. A wall
// plays body j with infinite mass and inertia (inv_m_j = inv_I_j = 0, r_j = infinite so r* = r_i).
//
// Each is a template on the scalar S and 3-vector V of one contact (double, Vec3) or of kLanes
// contacts side by side (Lanes, LaneVec3; lanes.h), so that one law serves both.
#include "agglofit/engine/lanes.h"
#include "agglofit/engine/vec.h"

namespace agglofit::engine {

template <class S, class V>
struct BasicContactGeometry {
  V n;               // unit normal, i -> j
  S delta;           // normal overlap [m], > 0 while touching
  V v_rel;           // velocity of j's contact point relative to i's [m/s]
  V w_rel;           // w_i - w_j [rad/s], for rolling resistance
  S r_i, r_j;        // lever arms from the centres to the contact point [m]; r_j = 0 for a wall
  S r_eff;           // equivalent radius r* = ri rj/(ri+rj) [m] (r_i for a wall)
  S m_eff;           // equivalent mass m* = mi mj/(mi+mj) [kg] (m_i for a wall)
  S inv_I_i, inv_I_j;  // inverse moments of inertia [1/(kg m^2)]
  double dt;         // time step [s]
};
using ContactGeometry = BasicContactGeometry<double, Vec3>;
using LaneContactGeometry = BasicContactGeometry<Lanes, LaneVec3>;

// History of a particle-particle or particle-wall contact; erased when the bodies separate.
struct ContactHistory {
  double delta_n0 = 0.0;      // plastic overlap: the overlap at which the unloading force is zero [m]
  Vec3 xi = Vec3::Zero();     // elastic tangential spring elongation, kept in the contact plane [m]
};

// kLanes histories side by side.
struct LaneContactHistory {
  Lanes delta_n0;
  LaneVec3 xi;
};

// A history that is not zero: a contact (or its plastic memory) to carry over a list rebuild. A zero
// history is indistinguishable from a new contact.
inline bool IsLive(const ContactHistory& h) {
  return h.delta_n0 != 0.0 || h.xi.x() != 0.0 || h.xi.y() != 0.0 || h.xi.z() != 0.0;
}

// Force and torques of one contact. The force on i is -force_on_j.
template <class V>
struct BasicContactResult {
  V force_on_j = V::Zero();
  V torque_i = V::Zero();
  V torque_j = V::Zero();
};
using ContactResult = BasicContactResult<Vec3>;
using LaneContactResult = BasicContactResult<LaneVec3>;

}  // namespace agglofit::engine
