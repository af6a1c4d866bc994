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

#include "agglofit/engine/lanes.h"

namespace agglofit::engine {

template <class S>
struct BasicTangentialSpring {
  S kt;          // tangential stiffness [N/m]
  double beta;   // dashpot factor 4/(1+(pi/ln e)^2) of Eq. (7) [-]; 0 = no dashpot
  S limit;       // Coulomb limit mu max(f_n + kc delta_n, 0) [N]
};
using TangentialSpring = BasicTangentialSpring<double>;

// v_t: tangential relative velocity of j's contact point [m/s]; returns the tangential force on j.
template <class S, class V>
AGGLOFIT_KERNEL V TangentialSpringForce(const BasicTangentialSpring<S>& s, const V& v_t, const S& m_eff, double dt,
                                        V& xi) {
  xi += v_t * dt;
  const S c_t = Sqrt(s.beta * m_eff * s.kt);
  const V stick = -s.kt * xi - c_t * v_t;
  const S f2 = SquaredNorm(stick);
  const auto slip = f2 > s.limit * s.limit;
  const V f = When(
      slip,
      [&] {
        const V spring = -s.kt * xi;
        const S spring_norm = Sqrt(SquaredNorm(spring));
        // Slip along the trial direction; when the trial force is all dashpot use that direction.
        const V dir = If(spring_norm > 0.0, [&] { return V(spring / spring_norm); }, [&] { return V(stick / Sqrt(f2)); });
        return V(s.limit * dir);
      },
      stick);
  xi = When(slip, [&] { return V(-f / s.kt); }, xi);
  return f;
}

}  // namespace agglofit::engine
