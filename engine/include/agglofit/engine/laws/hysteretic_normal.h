#pragma once
// Linear hysteretic normal spring with linear adhesion (Walton-Braun with Luding's adhesive branch).
//
// Paper Eq. (2): on loading the force follows the plastic slope k1; on unloading and reloading the
// elastic slope k2 through the plastic overlap delta_n0; below the adhesive line -kc delta_n the force
// follows that line. With trial = k2 (delta_n - delta_n0):
//   trial >= k1 delta_n           ->  f = k1 delta_n,   delta_n0 = delta_n (1 - k1/k2)   (plastic loading)
//   -kc delta_n < trial < k1 dn   ->  f = trial                                        (elastic)
//   trial <= -kc delta_n          ->  f = -kc delta_n,  delta_n0 = delta_n (1 + kc/k2)   (adhesive branch)
// Eq. (5): k2 = k1 / e^2 with e the restitution coefficient. Eq. (4), (8): k1 and kc scale with r*.
// Parameters [N/m]: k1 loading, k2 unloading (k2 >= k1), kc adhesion (0 = no adhesion).
// History: delta_n0 [m]. Positive force = repulsion.

#include "agglofit/engine/lanes.h"

namespace agglofit::engine {

template <class S>
struct BasicHystereticStiffness {
  S k1;  // loading (plastic) stiffness [N/m], Eq. (2), (4)
  S k2;  // unloading/reloading (elastic) stiffness [N/m], Eq. (5)
  S kc;  // adhesive stiffness [N/m], Eq. (8)
};
using HystereticStiffness = BasicHystereticStiffness<double>;

template <class S>
AGGLOFIT_KERNEL S HystereticNormalForce(const BasicHystereticStiffness<S>& k, S delta_n, S& delta_n0) {
  const S trial = k.k2 * (delta_n - delta_n0);
  const S loading = k.k1 * delta_n;
  const S adhesive = -k.kc * delta_n;
  const auto plastic = trial >= loading;
  const auto on_adhesive_line = And(Not(plastic), Not(trial > adhesive));
  delta_n0 = When(plastic, [&] { return S(delta_n * (1.0 - k.k1 / k.k2)); }, delta_n0);
  // The plastic overlap follows the adhesive line so that reloading starts from it (Luding 2008).
  delta_n0 = When(on_adhesive_line, [&] { return S(delta_n * (1.0 + k.kc / k.k2)); }, delta_n0);
  return Select(plastic, loading, Select(on_adhesive_line, adhesive, trial));
}

}  // namespace agglofit::engine
