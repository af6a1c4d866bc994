// Particle-wall contacts: restitution against a plane, oblique impact in gross sliding, the die
// cylinder and the reported wall force.
#include "agglofit/engine/observables.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

Model WallModel(double wall_friction) {
  return ModelFrom({{"contact", {{"rolling_friction", 0.0}, {"wall_friction", wall_friction}}},
                    {"gravity_m_s2", 0.0},
                    {"time_step_s", 2e-8}});
}

Simulation SphereOverFloor(const Model& m, const Vec3& v, double r = 20e-6) {
  State s;
  s.particles.Add(Vec3(0, 0, r + 1e-8), r, 1540.0 * 1e6, 1);
  s.particles.v(0) = v;
  Simulation sim(m, std::move(s));
  sim.AddWall(Wall::Plane("floor", Vec3::Zero(), Vec3::UnitZ()));
  return sim;
}

void RunUntilLeaving(Simulation& sim) {
  for (int k = 0; k < 200000; ++k) {
    { const StepStatus st_ = sim.Step(); ASSERT_TRUE(st_.ok()) << st_.message; }
    const Particles& p = sim.state().particles;
    if (k > 10 && p.x(0).z() > p.r(0) + 1e-8 && p.v(0).z() > 0) return;
  }
  FAIL() << "the sphere did not leave the wall";
}

TEST(PlaneWall, NormalImpactRestitutionIsSqrtK1OverK2) {
  // The wall acts as an infinite mass with r* = r: the same hysteretic cycle gives e = 0.5.
  Simulation sim = SphereOverFloor(WallModel(0.1), Vec3(0, 0, -0.05));
  RunUntilLeaving(sim);
  ExpectRelNear(0.025, sim.state().particles.v(0).z(), 5e-3, "rebound speed");
}

TEST(PlaneWall, ObliqueImpactInGrossSlidingLosesMuTimesNormalImpulse) {
  // Sliding throughout (tangential speed 1 m/s >> normal speed 0.05 m/s): the friction impulse is
  // mu_pw times the normal impulse m (1 + e) v_n, so v_t drops by 0.1 * 1.5 * 0.05 = 7.5e-3 m/s and
  // the spin grows by 5/2 of that over r: 937.5 rad/s (solid sphere, I = 2/5 m r^2). The contact point
  // still slides at the end (1 - 7.5e-3 - 20e-6 * 937.5 > 0), so the gross-sliding solution holds.
  Simulation sim = SphereOverFloor(WallModel(0.1), Vec3(1.0, 0, -0.05));
  RunUntilLeaving(sim);
  const Particles& p = sim.state().particles;
  ExpectRelNear(1.0 - 7.5e-3, p.v(0).x(), 1e-4, "tangential velocity after the impact");
  ExpectRelNear(937.5, p.w(0).y(), 5e-3, "spin after the impact");
  ExpectRelNear(0.025, p.v(0).z(), 5e-3, "normal rebound");
}

TEST(PlaneWall, ReportsTheForceOfTheParticlesAndCanBeRemoved) {
  // A sphere pressed into the floor by a constant overlap reports k1 delta on the wall (loading line).
  const Model m = WallModel(0.1);
  State s;
  const double r = 20e-6, delta = 1e-7;
  s.particles.Add(Vec3(0, 0, r - delta), r, 1540.0 * 1e6, 1);
  Simulation sim(m, std::move(s));
  const std::size_t w = sim.AddWall(Wall::Plane("floor", Vec3::Zero(), Vec3::UnitZ()));
  ASSERT_TRUE(sim.EvaluateForces().ok());
  // Against a wall r* = r: k1 = 3e4 N/m * r / r*_ref (Table 1's mean at the PSD's mean r*).
  const auto& law = std::get<PaperContactLaw>(m.wall_contact);
  ExpectRelNear(-3e4 * r / MeanEquivalentRadius({}) * delta, sim.state().walls[w].force.z(), 1e-9, "force on the wall");
  EXPECT_EQ(0.0, law.kc_coef) << "no adhesion to walls";
  sim.RemoveWall(w);
  { const StepStatus st_ = sim.Step(); ASSERT_TRUE(st_.ok()) << st_.message; }
  EXPECT_EQ(0.0, sim.state().particles.f(0).norm()) << "a removed wall exerts nothing";
}

TEST(CylinderWall, KeepsParticlesInsideTheDie) {
  // A sphere thrown radially at the die wall comes back with speed e v.
  State s;
  const double r = 20e-6, radius = 200e-6;
  s.particles.Add(Vec3(radius - r - 1e-8, 0, 0), r, 1540.0 * 1e6, 1);
  s.particles.v(0) = Vec3(0.05, 0, 0);
  Simulation die(WallModel(0.1), std::move(s));
  die.AddWall(Wall::Cylinder("die", Vec3::Zero(), Vec3::UnitZ(), radius));
  for (int k = 0; k < 20000; ++k) { const StepStatus st_ = die.Step(); ASSERT_TRUE(st_.ok()) << st_.message; }
  ExpectRelNear(-0.025, die.state().particles.v(0).x(), 5e-3, "rebound from the die wall");
}

}  // namespace
}  // namespace agglofit::testing
