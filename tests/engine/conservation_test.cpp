// Conservation laws of the many-body engine.
#include "agglofit/engine/observables.h"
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

TEST(ManyBody, ParticleCountAndMassAreConserved) {
  DieScenario d = SmallDie(400, 4);
  double mass0 = 0.0;
  for (double m : d.state.particles.mass) mass0 += m;
  Simulation sim(d.model, std::move(d.state));
  { const StepStatus st_ = sim.Run(1500); ASSERT_TRUE(st_.ok()) << st_.message; }
  double mass = 0.0;
  for (double m : sim.state().particles.mass) mass += m;
  EXPECT_EQ(400u, sim.state().particles.size());
  ExpectRelNear(mass0, mass, 1e-14, "total mass");
}

}  // namespace
}  // namespace agglofit::testing
