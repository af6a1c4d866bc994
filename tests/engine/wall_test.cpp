// Particle-wall contacts: restitution against a plane, oblique impact in gross sliding, the die
// cylinder and the reported wall force.
#include <omp.h>

#include <filesystem>

#include "agglofit/engine/checkpoint.h"
#include "agglofit/engine/observables.h"
#include "scenarios.h"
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
  // mu_pw times the normal impulse m (1 + e) v_n, so v_t drops by 0.1 * 1.5 * 0.05 = 7.5e-3 m/s. The
  // friction acts at the contact point, r - delta/2 from the centre, so the spin grows by
  // (mu / I) (r m (1 + e) v_n - 1/2 int delta f_n dt). On the hysteretic cycle (Eq. 2) loading is a
  // quarter wave of w1 = sqrt(k1/m) up to delta_max = v_n / w1: int delta f dt = k1 delta_max^2 pi / (4 w1);
  // unloading a quarter wave of w2 = sqrt(k2/m) about delta_0 = delta_max (1 - k1/k2) with amplitude
  // A = delta_max k1/k2: int = k2 A (delta_0 / w2 + A pi / (4 w2)). With k1 = 3e4 N/m (Eq. 4, r* = r)
  // the lever arm takes 4.3 % off the 937.5 rad/s of full radii (solid sphere, I = 2/5 m r^2). The
  // contact point still slides at the end (1 - 7.5e-3 - 20e-6 * 937.5 > 0), so gross sliding holds.
  Simulation sim = SphereOverFloor(WallModel(0.1), Vec3(1.0, 0, -0.05));
  RunUntilLeaving(sim);
  const Particles& p = sim.state().particles;
  const double r = 20e-6, m = SphereMass(r), vn = 0.05, k1 = 3e4, k2 = 1.2e5;
  const double w1 = std::sqrt(k1 / m), w2 = std::sqrt(k2 / m), d_max = vn / w1;
  const double d0 = d_max * (1 - k1 / k2), A = d_max * k1 / k2;
  const double delta_f = k1 * d_max * d_max * kPi / (4 * w1) + k2 * A * (d0 / w2 + A * kPi / (4 * w2));
  const double spin = 0.1 / (0.4 * m * r * r) * (r * m * 1.5 * vn - 0.5 * delta_f);
  ExpectRelNear(1.0 - 7.5e-3, p.v(0).x(), 1e-4, "tangential velocity after the impact");
  ExpectRelNear(spin, p.w(0).y(), 5e-3, "spin after the impact");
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
  // Against a wall r* = r: k1 = 5 r p_y (Eq. 4) = 5 x 20 um x 300 MPa = 3e4 N/m, Table 1's mean.
  const auto& law = std::get<PaperContactLaw>(m.wall_contact);
  ExpectRelNear(-3e4 * delta, sim.state().walls[w].force.z(), 1e-9, "force on the wall");
  EXPECT_EQ(0.0, law.kc_coef) << "no adhesion to walls";
  sim.RemoveWall(w);
  { const StepStatus st_ = sim.Step(); ASSERT_TRUE(st_.ok()) << st_.message; }
  EXPECT_EQ(0.0, sim.state().particles.f(0).norm()) << "a removed wall exerts nothing";
}

// Many spheres pressed into a floor and a ceiling by fixed overlaps, each on its loading line k1 delta:
// each wall reports the sum over its own spheres (spread over several chunks of 1,024 particles,
// with spheres between the walls that touch neither), with the same bits on one, two and three
// threads.
TEST(PlaneWall, EachWallReportsTheSumOfItsSpheresForcesWithTheSameBitsOnAnyThreadCount) {
  const double r = 20e-6, k1 = 3e4, height = 1e-3;  // k1 = 5 r p_y (Eq. 4, r* = r)
  const int before = omp_get_max_threads();
  std::vector<Vec3> floor_force, ceiling_force;
  double floor_sum = 0.0, ceiling_sum = 0.0;
  for (int threads : {1, 2, 3}) {
    omp_set_dynamic(0);
    omp_set_num_threads(threads);
    State s;
    floor_sum = ceiling_sum = 0.0;
    for (int k = 0; k < 6000; ++k) {
      const double x = 50e-6 * (k % 80), y = 50e-6 * (k / 80);  // 50 um apart: no two spheres touch
      const double delta = 1e-8 * (1 + k % 7);
      double z = 0.5 * height;
      if (k % 3 == 0) {
        z = height - r + delta;
        ceiling_sum += k1 * delta;
      } else if (k % 5 != 0) {
        z = r - delta;
        floor_sum += k1 * delta;
      }
      s.particles.Add(Vec3(x, y, z), r, 1540.0 * 1e6, k + 1);
    }
    Simulation sim(WallModel(0.1), std::move(s));
    const std::size_t floor = sim.AddWall(Wall::Plane("floor", Vec3::Zero(), Vec3::UnitZ()));
    const std::size_t ceiling = sim.AddWall(Wall::Plane("ceiling", Vec3(0, 0, height), -Vec3::UnitZ()));
    ASSERT_TRUE(sim.EvaluateForces().ok());
    floor_force.push_back(sim.state().walls[floor].force);
    ceiling_force.push_back(sim.state().walls[ceiling].force);
  }
  omp_set_num_threads(before);
  ExpectRelNear(-floor_sum, floor_force[0].z(), 1e-9, "floor");
  ExpectRelNear(ceiling_sum, ceiling_force[0].z(), 1e-9, "ceiling");
  EXPECT_EQ(0.0, floor_force[0].head<2>().norm()) << "no tangential force at rest";
  for (std::size_t t = 1; t < floor_force.size(); ++t) {
    EXPECT_EQ(floor_force[0].z(), floor_force[t].z()) << t + 1 << " threads";
    EXPECT_EQ(ceiling_force[0].z(), ceiling_force[t].z()) << t + 1 << " threads";
  }
}

// A removed wall frees its per-particle histories (the die's three walls would otherwise hold 96 bytes
// per particle through the bonded stage); the particles' re-ordering at each neighbour build and a
// checkpoint round trip carry on without them.
TEST(PlaneWall, ARemovedWallHoldsNoHistoriesThroughReorderingAndCheckpoints) {
  DieScenario d = SmallDie(300, 4);
  Simulation sim(d.model, std::move(d.state));
  { const StepStatus st_ = sim.Run(1500); ASSERT_TRUE(st_.ok()) << st_.message; }
  sim.RemoveWall(d.piston);
  EXPECT_TRUE(sim.state().walls[d.piston].history.empty());
  const std::uint64_t builds = sim.state().list_builds;
  { const StepStatus st_ = sim.Run(1500); ASSERT_TRUE(st_.ok()) << st_.message; }
  ASSERT_GT(sim.state().list_builds, builds) << "the particles were re-ordered (reorder_every_builds = 1)";
  EXPECT_TRUE(sim.state().walls[d.piston].history.empty());
  for (std::size_t w = 0; w < sim.state().walls.size(); ++w)
    if (w != d.piston) {
      EXPECT_EQ(300u, sim.state().walls[w].history.size()) << sim.state().walls[w].name;
    }
  const std::string path = ScratchPath("removed_wall.ckpt");
  SaveCheckpoint(path, sim.state());
  Simulation back(d.model, LoadCheckpoint(path).state);
  std::filesystem::remove(path);
  EXPECT_TRUE(back.state().walls[d.piston].history.empty());
  EXPECT_FALSE(back.state().walls[d.piston].active);
  { const StepStatus st_ = back.Run(100); ASSERT_TRUE(st_.ok()) << st_.message; }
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
