#pragma once
// The geometry of a touching particle pair as the contact laws see it, shared by the force loop and
// the measurements so that both evaluate exactly the same contact.
#include "agglofit/engine/laws/contact_geometry.h"
#include "agglofit/engine/particles.h"

namespace agglofit::engine::detail {

// From the pair's own quantities, for one pair (double, Vec3) or kLanes of them (Lanes, LaneVec3):
// d = x_j (its periodic image) - x_i, with |d| = dist < ri + rj.
template <class S, class V>
AGGLOFIT_KERNEL BasicContactGeometry<S, V> PairGeometryOf(const V& d, const S& dist, const S& ri, const S& rj,
                                                          const V& vi, const V& vj, const V& wi, const V& wj,
                                                          const S& inv_m_i, const S& inv_m_j, const S& inv_I_i,
                                                          const S& inv_I_j, double dt) {
  BasicContactGeometry<S, V> g;
  g.n = d * S(1.0 / dist);
  g.delta = ri + rj - dist;
  // The contact point is the middle of the overlap: the lever arms r - delta/2 add up to the centre
  // distance, so the tangential force and its torques conserve angular momentum.
  g.r_i = ri - 0.5 * g.delta;
  g.r_j = rj - 0.5 * g.delta;
  g.v_rel = vj - vi - Cross(V(g.r_i * wi + g.r_j * wj), g.n);
  g.w_rel = wi - wj;
  g.r_eff = ri * rj / (ri + rj);
  g.m_eff = 1.0 / (inv_m_i + inv_m_j);
  g.inv_I_i = inv_I_i;
  g.inv_I_j = inv_I_j;
  g.dt = dt;
  return g;
}

AGGLOFIT_KERNEL ContactGeometry PairGeometry(const Particles& p, std::uint32_t i, std::uint32_t j, const Vec3& d,
                                             double dist, double dt) {
  return PairGeometryOf(d, dist, p.r(i), p.r(j), p.v(i), p.v(j), p.w(i), p.w(j), p.inv_m(i), p.inv_m(j),
                        p.inv_I(i), p.inv_I(j), dt);
}

}  // namespace agglofit::engine::detail
