// Conservation laws of the many-body engine.
#include <cmath>

#include "agglofit/engine/observables.h"
#include "agglofit/engine/psd.h"
#include "scenarios.h"

namespace agglofit::testing {
namespace {

TEST(ManyBody, LinearMomentumIsConservedWithoutWallsAndGravity) {
  // Every contact applies equal and opposite forces, so the total momentum stays at its initial
  // value up to round-off (relative to the sum of |m v|).
  const Model m = ModelFrom({{"gravity_m_s2", 0.0}});
  Simulation sim(m, PeriodicCloud(600, 9));
  const Vec3 q0 = TotalMomentum(sim.state().particles);
  double scale = 0.0;
  for (std::size_t i = 0; i < sim.state().particles.size(); ++i)
    scale += sim.state().particles.m(i) * sim.state().particles.v(i).norm();
  { const StepStatus st_ = sim.Run(3000); ASSERT_TRUE(st_.ok()) << st_.message; }
  EXPECT_GT(CountTouchingPairs(sim.state()), 10u) << "the test needs collisions";
  EXPECT_LT((TotalMomentum(sim.state().particles) - q0).norm(), 1e-12 * scale);
}

TEST(ManyBody, LinearMomentumIsConservedWithBonds) {
  // A bond's j side is recomputed from its record in the particle pass: it must be the exact
  // mirror of the i side the bond pass applied.
  const Model m = ModelFrom({{"gravity_m_s2", 0.0}});
  Simulation sim(m, PeriodicCloud(600, 9));
  { const StepStatus st_ = sim.Run(3000); ASSERT_TRUE(st_.ok()) << st_.message; }
  ASSERT_GT(sim.FormBonds().bonds, 5u) << "the test needs bonds";
  Particles& p = sim.mutable_state().particles;
  Rng rng(4);
  for (std::size_t i = 0; i < p.size(); ++i)
    p.w(i) = Vec3(rng.Uniform(-300, 300), rng.Uniform(-300, 300), rng.Uniform(-300, 300));  // load the bonds
  const Vec3 q0 = TotalMomentum(p);
  double scale = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) scale += p.m(i) * p.v(i).norm();
  { const StepStatus st_ = sim.Run(2000); ASSERT_TRUE(st_.ok()) << st_.message; }
  EXPECT_GT(sim.state().bonds.CountIntact(), 0u);
  EXPECT_LT((TotalMomentum(sim.state().particles) - q0).norm(), 1e-12 * scale);
}

// A cloud in open space (no walls, no periodic images) contracting onto its centre with random
// spins: many collisions with adhesion and friction.
State ContractingCloud(std::size_t n, std::uint64_t seed) {
  Rng rng(seed);
  const std::vector<double> radii = SampleRadii({}, n, rng);
  double solid = 0.0;
  for (double r : radii) solid += 4.0 / 3.0 * kPi * r * r * r;
  const double half = 0.5 * std::cbrt(solid / 0.30);
  InsertionRegion region;
  region.lo = Vec3(-half, -half, -half);
  region.hi = Vec3(half, half, half);
  const std::vector<Vec3> pos = RandomSequentialAddition(radii, region, rng);
  State s;
  for (std::size_t i = 0; i < n; ++i) {
    s.particles.Add(pos[i], radii[i], 1540.0 * 1e6, static_cast<std::int64_t>(i));
    // 0.05 m/s towards the centre at the edge: the cloud closes by several radii within the run.
    s.particles.v(i) = -pos[i] * (0.05 / half) + Vec3(rng.Uniform(-0.01, 0.01), rng.Uniform(-0.01, 0.01), rng.Uniform(-0.01, 0.01));
    s.particles.w(i) = Vec3(rng.Uniform(-500, 500), rng.Uniform(-500, 500), rng.Uniform(-500, 500));
  }
  return s;
}

// Total angular momentum about the origin: orbital sum x m v plus spin I w (solid spheres).
Vec3 AngularMomentum(const Particles& p, double& scale) {
  Vec3 l = Vec3::Zero();
  scale = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 orbital = p.x(i).cross(p.m(i) * p.v(i));
    const Vec3 spin = 0.4 * p.m(i) * p.r(i) * p.r(i) * p.w(i);
    l += orbital + spin;
    scale += orbital.norm() + spin.norm();
  }
  return l;
}

TEST(ManyBody, AngularMomentumIsConservedInOpenSpace) {
  // Each contact's forces are equal and opposite and its tangential force acts at one point (lever
  // arms adding up to the centre distance), so the torque of every contact about any point vanishes;
  // velocity Verlet keeps the total angular momentum of such forces exactly (the drift moves x along
  // v, adding v x m v = 0). What is left is round-off, a few 1e-16 of the sum of |L_i| per step, well
  // under 1e-11 over the run (lever arms at the full radii, which are not at one point, change L by
  // delta n x f_t per contact and step: far above it). The rolling torque is off: the paper's (EDEM
  // type A) gives each sphere mu_r |f_n| times its own radius, which is not equal and opposite.
  const Model m = ModelFrom({{"gravity_m_s2", 0.0}, {"contact", {{"rolling_friction", 0.0}}}});
  Simulation sim(m, ContractingCloud(600, 5));
  double scale0 = 0.0;
  const Vec3 l0 = AngularMomentum(sim.state().particles, scale0);
  double tangential = 0.0;
  for (int k = 0; k < 10; ++k) {
    { const StepStatus st_ = sim.Run(300); ASSERT_TRUE(st_.ok()) << st_.message; }
    const Particles& p = sim.state().particles;
    for (std::size_t i = 0; i < p.size(); ++i) tangential = std::max(tangential, p.t(i).norm());
  }
  EXPECT_GT(CountTouchingPairs(sim.state()), 40u) << "the test needs collisions";
  EXPECT_GT(tangential, 0.0) << "the test needs tangential forces";
  double scale = 0.0;
  const Vec3 l = AngularMomentum(sim.state().particles, scale);
  EXPECT_LT((l - l0).norm(), 1e-11 * scale0) << "L0 " << l0.transpose() << ", L " << l.transpose();
}

}  // namespace
}  // namespace agglofit::testing
