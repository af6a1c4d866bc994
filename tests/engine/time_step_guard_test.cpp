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
  // With stiffness proportional to r*, the smallest pair has both the smallest mass and the smallest
  // stiffness: k2(2.5 um) = 1.2e5 * 2.5 / r*_ref. The default 3e-6 s is inside the bound.
  const Model m = ModelFrom({});
  State s;
  s.particles.Add(Vec3::Zero(), 5e-6, 1.54e9, 1);
  s.particles.Add(Vec3(1e-4, 0, 0), 36e-6, 1.54e9, 2);
  const StabilityBound b = ComputeStabilityBound(m, s);
  // Smallest: the unloading spring of two 5 um spheres (or one against a wall: same m*/k ratio),
  // 2 sqrt((m/2) / (1.2e5 * 2.5e-6 / r*_ref)) = 7.14e-6 s with r*_ref = 9.473 um.
  const double k2 = 1.2e5 * 2.5e-6 / MeanEquivalentRadius({});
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
