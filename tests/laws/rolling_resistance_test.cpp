// Constant directional rolling torque with its no-overshoot clamp.
#include "agglofit/engine/laws/rolling_resistance.h"

#include "test_util.h"

namespace agglofit::testing {
namespace {

TEST(RollingResistance, TorqueIsCappedAtMuRTimesNormalForceTimesRadius) {
  // A fast relative spin gets the full torque mu_r |f_n| R_i, opposite to w_i - w_j; j gets mu_r |f_n| R_j.
  const double r = 20e-6, m = SphereMass(r);
  ContactGeometry g = RestingGeometry(1e-7, r, 2 * r, m, 8 * m, 3e-6);
  g.w_rel = Vec3(0, 0, 50.0);
  ContactResult out;
  AddRollingTorque(0.01, 0.2, g, out);
  ExpectRelNear(-0.01 * 0.2 * r, out.torque_i.z(), 1e-12, "torque on i");
  ExpectRelNear(0.01 * 0.2 * 2 * r, out.torque_j.z(), 1e-12, "torque on j");
  EXPECT_EQ(0.0, out.torque_i.x());
}

TEST(RollingResistance, SmallSpinIsBroughtExactlyToRestInOneStep) {
  // If the full torque would reverse the relative spin within dt, it is scaled to stop it exactly:
  // dt (tau_i / I_i + tau_j / I_j) = |w_rel|.
  const double r = 20e-6, m = SphereMass(r);
  ContactGeometry g = RestingGeometry(1e-7, r, r, m, m, 3e-6);
  g.w_rel = Vec3(1e-6, 0, 0);
  ContactResult out;
  AddRollingTorque(0.01, 0.2, g, out);
  const double dw = g.dt * (-out.torque_i.x() * g.inv_I_i + out.torque_j.x() * g.inv_I_j);
  ExpectRelNear(1e-6, dw, 1e-12, "change of relative spin over one step");
}

}  // namespace
}  // namespace agglofit::testing
