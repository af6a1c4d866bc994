#pragma once
// The paper's particle contact (Sec. 3): hysteretic normal spring with linear adhesion (Eq. 2-5, 8),
// incremental tangential spring with dashpot and Coulomb limit (Eq. 6-7), constant rolling torque.
//
// Stiffness scaling (SPEC "Normal contact"): with scale_with_r_eff every stiffness is
// coef * r*, so that "equivalent_radius" (coef = k_mean / r*_ref, means equal Table 1) and "eq4"
// (k1 = 5 p_y r*, kc = pi k_adh r*) are the same kernel; "uniform" uses coef as the stiffness itself.
#include <cmath>

#include "agglofit/engine/laws/contact_geometry.h"
#include "agglofit/engine/laws/hysteretic_normal.h"
#include "agglofit/engine/laws/rolling_resistance.h"
#include "agglofit/engine/laws/tangential_spring.h"

namespace agglofit::engine {

struct PaperContactLaw {
  bool scale_with_r_eff = true;
  double k1_coef = 0.0;  // [N/m] per [m] of r* when scaled, else [N/m]
  double k2_coef = 0.0;  // same unit as k1_coef; k2 = k1 / e^2
  double kc_coef = 0.0;  // same unit; 0 disables adhesion (walls, bonded stage)
  double kt_coef = 0.0;  // same unit; default kt = k1
  double beta = 0.0;     // 4 / (1 + (pi / ln e)^2), Eq. (7)
  double mu = 0.5;       // sliding friction [-]
  double mu_roll = 0.01; // rolling friction [-]

  HystereticStiffness Stiffness(double r_eff) const {
    const double s = scale_with_r_eff ? r_eff : 1.0;
    return {k1_coef * s, k2_coef * s, kc_coef * s};
  }

  template <class S, class V, class H>
  AGGLOFIT_KERNEL BasicContactResult<V> Evaluate(const BasicContactGeometry<S, V>& g, H& h) const {
    const S s = scale_with_r_eff ? g.r_eff : Splat<S>(1.0);
    const BasicHystereticStiffness<S> k{k1_coef * s, k2_coef * s, kc_coef * s};
    const S fn = HystereticNormalForce(k, g.delta, h.delta_n0);

    const S vn = Dot(g.v_rel, g.n);
    const V vt = g.v_rel - vn * g.n;
    RotateIntoPlane(h.xi, g.n);
    const BasicTangentialSpring<S> spring{kt_coef * s, beta, mu * Max(S(fn + k.kc * g.delta), S{})};
    const V ft = TangentialSpringForce(spring, vt, g.m_eff, g.dt, h.xi);

    BasicContactResult<V> out;
    out.force_on_j = fn * g.n + ft;
    const V nxft = Cross(g.n, ft);
    out.torque_i = -g.r_i * nxft;
    out.torque_j = -g.r_j * nxft;
    AddRollingTorque(mu_roll, Abs(fn), g, out);
    return out;
  }
};

}  // namespace agglofit::engine
