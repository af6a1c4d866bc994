#pragma once
// Linear spring-dashpot with tangential history: the peers' benchmark law, LAMMPS gran/hooke/history.
//
//   f_n = kn delta_n - m* gamma_n v_n
//   xi <- rotated into the contact plane + v_t dt;  f_t = -kt xi - m* gamma_t v_t
//   |f_t| <= mu |f_n|; on slip xi is reset so that kt xi + m* gamma_t v_t equals the limit
// Parameters: kn, kt [N/m]; gamma_n, gamma_t [1/s] (per unit of m*); mu [-]. No rolling, no adhesion.
#include <cmath>

#include "agglofit/engine/laws/contact_geometry.h"

namespace agglofit::engine {

struct LinearContactLaw {
  double kn = 1.2e5;
  double kt = 1.2e5;
  double gamma_n = 4e4;
  double gamma_t = 2e4;
  double mu = 0.5;

  template <class S, class V, class H>
  AGGLOFIT_KERNEL BasicContactResult<V> Evaluate(const BasicContactGeometry<S, V>& g, H& h) const {
    const S vn = Dot(g.v_rel, g.n);
    const S fn = kn * g.delta - g.m_eff * gamma_n * vn;
    const V vt = g.v_rel - vn * g.n;
    RotateIntoPlane(h.xi, g.n);
    h.xi += vt * g.dt;
    const V damp = g.m_eff * gamma_t * vt;
    const V stick = -kt * h.xi - damp;
    const S limit = mu * Abs(fn);
    const S ft2 = SquaredNorm(stick);
    const auto slip = ft2 > limit * limit;
    const S ratio = When(slip, [&] { return S(limit / Sqrt(ft2)); }, S{});
    h.xi = When(slip, [&] { return V(ratio * (h.xi + damp / kt) - damp / kt); }, h.xi);
    const V ft = When(slip, [&] { return V(stick * ratio); }, stick);

    BasicContactResult<V> out;
    out.force_on_j = fn * g.n + ft;
    const V nxft = Cross(g.n, ft);
    out.torque_i = -g.r_i * nxft;
    out.torque_j = -g.r_j * nxft;
    return out;
  }
};

}  // namespace agglofit::engine
