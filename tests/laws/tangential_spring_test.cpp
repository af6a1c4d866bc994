// Incremental tangential spring with Coulomb limit (paper Eq. 6-7).
#include "agglofit/engine/laws/tangential_spring.h"

#include "test_util.h"

namespace agglofit::testing {
namespace {

TEST(TangentialSpring, SticksWithSlopeKtBelowTheCoulombLimit) {
  // No dashpot: the force is -kt times the accumulated displacement while below mu f_n.
  const TangentialSpring s{1e4, 0.0, 0.5 * 0.1};  // limit 0.05 N
  Vec3 xi = Vec3::Zero();
  const double dt = 1e-6;
  const Vec3 vt(1e-3, 0, 0);  // 1 nm per step
  Vec3 f;
  for (int k = 0; k < 100; ++k) f = TangentialSpringForce(s, vt, 1.0, dt, xi);
  ExpectRelNear(-1e4 * 100e-9, f.x(), 1e-9, "stick force -kt * 100 nm");
}

TEST(TangentialSpring, SlipsAtTheCoulombLimitAndUnloadsWithKt) {
  // Stick until kt xi = mu f_n (5 um of travel at kt = 1e4, limit 0.05 N), then slide at the limit.
  // On reversal the spring unloads from the limit with slope kt (stick-slip hysteresis).
  const TangentialSpring s{1e4, 0.0, 0.05};
  Vec3 xi = Vec3::Zero();
  const double dt = 1e-6;
  Vec3 f;
  for (int k = 0; k < 10000; ++k) f = TangentialSpringForce(s, Vec3(1e-1, 0, 0), 1.0, dt, xi);  // 10 um
  ExpectRelNear(-0.05, f.x(), 1e-12, "sliding force equals the Coulomb limit");
  ExpectRelNear(0.05 / 1e4, xi.x(), 1e-12, "spring truncated to limit / kt");
  for (int k = 0; k < 10; ++k) f = TangentialSpringForce(s, Vec3(-1e-1, 0, 0), 1.0, dt, xi);  // back 1 um
  ExpectRelNear(-0.05 + 1e4 * 1e-6, f.x(), 1e-9, "unloading from the limit with slope kt");
}

TEST(TangentialSpring, DashpotFollowsEquationSeven) {
  // c_t = sqrt(4 m* kt / (1 + (pi/ln e)^2)); for e = 0.5, m* = 2 kg, kt = 1e4 N/m: beta = 4/(1+(pi/ln .5)^2).
  const double ln_e = std::log(0.5);
  const double beta = 4.0 / (1.0 + (kPi / ln_e) * (kPi / ln_e));
  const TangentialSpring s{1e4, beta, 1e9};
  Vec3 xi = Vec3::Zero();
  const Vec3 vt(0, 2e-3, 0);
  const Vec3 f = TangentialSpringForce(s, vt, 2.0, 1e-9, xi);
  const double c_t = std::sqrt(4.0 * 2.0 * 1e4 / (1.0 + std::pow(kPi / ln_e, 2)));
  ExpectRelNear(-(1e4 * 2e-12 + c_t * 2e-3), f.y(), 1e-12, "spring plus dashpot force");
}

}  // namespace
}  // namespace agglofit::testing
