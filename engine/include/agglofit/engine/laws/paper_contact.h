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

  AGGLOFIT_KERNEL ContactResult Evaluate(const ContactGeometry& g, ContactHistory& h) const {
    const double s = scale_with_r_eff ? g.r_eff : 1.0;
    const HystereticStiffness k{k1_coef * s, k2_coef * s, kc_coef * s};
    const double fn = HystereticNormalForce(k, g.delta, h.delta_n0);

    const double vn = g.v_rel.dot(g.n);
    const Vec3 vt = g.v_rel - vn * g.n;
    RotateIntoPlane(h.xi, g.n);
    const TangentialSpring spring{kt_coef * s, beta, mu * std::max(fn + k.kc * g.delta, 0.0)};
    const Vec3 ft = TangentialSpringForce(spring, vt, g.m_eff, g.dt, h.xi);

    ContactResult out;
    out.force_on_j = fn * g.n + ft;
    const Vec3 nxft = g.n.cross(ft);
    out.torque_i = -g.r_i * nxft;
    out.torque_j = -g.r_j * nxft;
    AddRollingTorque(mu_roll, std::abs(fn), g, out);
    return out;
  }
};

}  // namespace agglofit::engine
