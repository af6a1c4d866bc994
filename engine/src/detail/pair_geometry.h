#pragma once
// The geometry of a touching particle pair as the contact laws see it, shared by the force loop and
// the measurements so that both evaluate exactly the same contact.
#include "agglofit/engine/laws/contact_geometry.h"
#include "agglofit/engine/particles.h"

namespace agglofit::engine::detail {

// d = x_j (its periodic image) - x_i, with |d| = dist < ri + rj.
AGGLOFIT_KERNEL ContactGeometry PairGeometry(const Particles& p, std::uint32_t i, std::uint32_t j, const Vec3& d,
                                             double dist, double dt) {
  const double ri = p.r(i), rj = p.r(j);
  ContactGeometry g;
  g.n = d * (1.0 / dist);
  g.delta = ri + rj - dist;
  // The contact point is the middle of the overlap: the lever arms r - delta/2 add up to the centre
  // distance, so the tangential force and its torques conserve angular momentum.
  g.r_i = ri - 0.5 * g.delta;
  g.r_j = rj - 0.5 * g.delta;
  const Vec3 wi = p.w(i), wj = p.w(j);
  g.v_rel = p.v(j) - p.v(i) - (g.r_i * wi + g.r_j * wj).cross(g.n);
  g.w_rel = wi - wj;
  g.r_eff = ri * rj / (ri + rj);
  g.m_eff = 1.0 / (p.inv_m(i) + p.inv_m(j));
  g.inv_I_i = p.inv_I(i);
  g.inv_I_j = p.inv_I(j);
  g.dt = dt;
  return g;
}

}  // namespace agglofit::engine::detail
