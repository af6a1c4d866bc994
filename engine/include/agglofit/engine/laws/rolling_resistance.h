#pragma once
// Constant directional rolling resistance (EDEM's "type A"), SPEC "Tangential contact ... and rolling".
//
//   tau_i = -mu_r |f_n| R_i u,   tau_j = +mu_r |f_n| R_j u,   u = (w_i - w_j) / |w_i - w_j|
// A constant torque reverses the relative spin within one step when that spin is small and then
// chatters around rest; the torque is therefore scaled down to the value that brings the relative
// spin exactly to rest in one step when that is smaller (no constant, only a no-overshoot clamp).
// Parameters: mu_r [-] (paper 0.01). No history.
#include <cmath>

#include "agglofit/engine/laws/contact_geometry.h"

namespace agglofit::engine {

AGGLOFIT_KERNEL void AddRollingTorque(double mu_r, double fn_abs, const ContactGeometry& g, ContactResult& out) {
  const double w2 = g.w_rel.squaredNorm();
  if (w2 == 0.0 || mu_r == 0.0 || fn_abs == 0.0) return;
  const double m_i = mu_r * fn_abs * g.r_i;
  const double m_j = mu_r * fn_abs * g.r_j;
  // Change of |w_rel| over one step under the full torque: dt (m_i/I_i + m_j/I_j). Clamped, the torque
  // is (m / dw) w_rel; otherwise m w_rel / |w_rel| (no square root in the clamped case).
  const double dw = g.dt * (m_i * g.inv_I_i + m_j * g.inv_I_j);
  const double k = dw * dw > w2 ? 1.0 / dw : 1.0 / std::sqrt(w2);
  out.torque_i -= (m_i * k) * g.w_rel;
  out.torque_j += (m_j * k) * g.w_rel;
}

}  // namespace agglofit::engine
