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

template <class S, class V>
AGGLOFIT_KERNEL void AddRollingTorque(double mu_r, const S& fn_abs, const BasicContactGeometry<S, V>& g,
                                      BasicContactResult<V>& out) {
  if (mu_r == 0.0) return;
  const S w2 = SquaredNorm(g.w_rel);
  const auto turning = And(Not(w2 == 0.0), Not(fn_abs == 0.0));
  if (!Any(turning)) return;
  const S m_i = mu_r * fn_abs * g.r_i;
  const S m_j = mu_r * fn_abs * g.r_j;
  // Change of |w_rel| over one step under the full torque: dt (m_i/I_i + m_j/I_j). Clamped, the torque
  // is (m / dw) w_rel; otherwise m w_rel / |w_rel| (no square root in the clamped case).
  const S dw = g.dt * (m_i * g.inv_I_i + m_j * g.inv_I_j);
  const S k = If(dw * dw > w2, [&] { return S(1.0 / dw); }, [&] { return S(1.0 / Sqrt(w2)); });
  out.torque_i = Select(turning, V(out.torque_i - (m_i * k) * g.w_rel), out.torque_i);
  out.torque_j = Select(turning, V(out.torque_j + (m_j * k) * g.w_rel), out.torque_j);
}

}  // namespace agglofit::engine
