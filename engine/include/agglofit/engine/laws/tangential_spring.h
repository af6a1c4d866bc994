#pragma once
// Incremental tangential spring with a velocity dashpot and a Coulomb limit, paper Eq. (6)-(7).
//
//   xi  <- xi rotated into the current contact plane, + v_t dt
//   f_t  = -kt xi - c_t v_t,   c_t = sqrt(4 m* kt / (1 + (pi / ln e)^2))            (stick, Eq. 7)
//   |f_t| <= mu * max(f_n + kc delta_n, 0)                         (Coulomb, Luding's adhesive shift)
// On slip the force is the limit along the trial direction, without the dashpot (Eq. 6 second branch),
// and the spring is truncated to it (xi = -f_t / kt) so that it unloads from the limit.
// Parameters: kt [N/m], damping factor beta = 4/(1+(pi/ln e)^2) [-], mu [-]. History: xi [m].
#include <cmath>

#include "agglofit/engine/vec.h"

namespace agglofit::engine {

struct TangentialSpring {
  double kt;     // tangential stiffness [N/m]
  double beta;   // dashpot factor 4/(1+(pi/ln e)^2) of Eq. (7) [-]; 0 = no dashpot
  double limit;  // Coulomb limit mu max(f_n + kc delta_n, 0) [N]
};

// v_t: tangential relative velocity of j's contact point [m/s]; returns the tangential force on j.
AGGLOFIT_KERNEL Vec3 TangentialSpringForce(const TangentialSpring& s, const Vec3& v_t, double m_eff, double dt,
                                  Vec3& xi) {
  xi += v_t * dt;
  const double c_t = std::sqrt(s.beta * m_eff * s.kt);
  Vec3 f = -s.kt * xi - c_t * v_t;
  const double f2 = f.squaredNorm();
  if (f2 > s.limit * s.limit) {
    const Vec3 spring = -s.kt * xi;
    const double spring_norm = spring.norm();
    // Slip along the trial direction; when the trial force is all dashpot use that direction.
    const Vec3 dir = spring_norm > 0.0 ? Vec3(spring / spring_norm) : Vec3(f / std::sqrt(f2));
    f = s.limit * dir;
    xi = -f / s.kt;
  }
  return f;
}

}  // namespace agglofit::engine
