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

  AGGLOFIT_KERNEL ContactResult Evaluate(const ContactGeometry& g, ContactHistory& h) const {
    const double vn = g.v_rel.dot(g.n);
    const double fn = kn * g.delta - g.m_eff * gamma_n * vn;
    const Vec3 vt = g.v_rel - vn * g.n;
    RotateIntoPlane(h.xi, g.n);
    h.xi += vt * g.dt;
    const Vec3 damp = g.m_eff * gamma_t * vt;
    Vec3 ft = -kt * h.xi - damp;
    const double limit = mu * std::abs(fn);
    const double ft2 = ft.squaredNorm();
    if (ft2 > limit * limit) {
      const double ratio = limit / std::sqrt(ft2);
      h.xi = ratio * (h.xi + damp / kt) - damp / kt;
      ft *= ratio;
    }
    ContactResult out;
    out.force_on_j = fn * g.n + ft;
    const Vec3 nxft = g.n.cross(ft);
    out.torque_i = -g.r_i * nxft;
    out.torque_j = -g.r_j * nxft;
    return out;
  }
};

}  // namespace agglofit::engine
