// The stability bound and the refusal of a time step above it.
#include "agglofit/engine/time_step_guard.h"

#include "test_util.h"

namespace agglofit::testing {
namespace {

TEST(TimeStepGuard, RefusesThePeersDtForFiveMicronSpheresWithUniformStiffness) {
  // SPEC: with kt = kn = 1.2e5 N/m, two 5 um spheres (m = 1.54e9 * 4/3 pi (5e-6)^3 = 8.063e-7 kg,
  // m* = m/2) are unstable at 3e-6 s: the tangential mode with rotation has effective mass 2/7 m*,
  // so dt < 2 sqrt(2/7 * 4.032e-7 / 1.2e5) = 1.960e-6 s.
  const Model m = ModelFrom({{"contact", {{"law", "linear"}}}});
  const State s = TwoSpheres(5e-6, 5e-6, 1e-5, Vec3::Zero(), Vec3::Zero());
  const double m_eff = 0.5 * SphereMass(5e-6);
  const double expected = 2.0 * std::sqrt(2.0 / 7.0 * m_eff / 1.2e5);
  ExpectRelNear(expected, ComputeStabilityBound(m, s).dt, 1e-12, "stability bound");
  try {
    Simulation sim(m, s);
    FAIL() << "a time step above the bound was accepted";
  } catch (const TimeStepError& e) {
    const std::string msg = e.what();
    EXPECT_NE(std::string::npos, msg.find("stability bound")) << msg;
    EXPECT_NE(std::string::npos, msg.find("1.96e-06")) << "the message prints the bound: " << msg;
  }
}

TEST(TimeStepGuard, AcceptsTheDefaultModelOverThePsdExtremes) {
  // Eq. 4 makes every stiffness proportional to r*, so the smallest pair has both the smallest mass
  // and the smallest stiffness: two 5 um spheres, r* = 2.5 um, k2 = 4 x 5 x 300 MPa x 2.5 um =
  // 1.5e4 N/m, m* = m/2 (a 5 um sphere on a wall: k2 twice and m* twice, the same ratio). The
  // tangential mode, 2/7 m* on kt = k1 = k2/4, is slower. Bound 2 sqrt(m* / k2) = 1.04e-5 s.
  const Model m = ModelFrom({});
  State s;
  s.particles.Add(Vec3::Zero(), 5e-6, 1.54e9, 1);
  s.particles.Add(Vec3(1e-4, 0, 0), 36e-6, 1.54e9, 2);
  const StabilityBound b = ComputeStabilityBound(m, s);
  const double k2 = 4.0 * 5.0 * 300e6 * 2.5e-6;
  ExpectRelNear(2.0 * std::sqrt(0.5 * SphereMass(5e-6) / k2), b.dt, 1e-9, "bound of the default model");
  EXPECT_GT(b.dt, 3e-6) << b.limiting;
  EXPECT_NO_THROW(Simulation(m, s));
}

TEST(TimeStepGuard, ZeroOrNegativeTimeStepIsRefused) {
  Model m = ModelFrom({});
  m.dt = 0.0;
  EXPECT_THROW(Simulation(m, TwoSpheres(2e-5, 2e-5, 1e-4, Vec3::Zero(), Vec3::Zero())), TimeStepError);
}

}  // namespace
}  // namespace agglofit::testing
