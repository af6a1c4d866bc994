// The result does not depend on the number of threads, bit for bit.
#include <omp.h>

#include "agglofit/engine/observables.h"
#include "scenarios.h"

namespace agglofit::testing {
namespace {

std::uint64_t DieHash(int threads) {
  omp_set_num_threads(threads);
  DieScenario d = SmallDie(700, 21);
  Simulation sim(d.model, std::move(d.state));
  { const StepStatus st_ = sim.Run(1500); EXPECT_TRUE(st_.ok()) << st_.message; }
  EXPECT_GT(CountTouchingPairs(sim.state()), 300u) << "the scenario should bring the particles into contact";
  sim.FormBonds();
  sim.mutable_state().walls[d.piston].velocity = Vec3(0, 0, -0.1);
  { const StepStatus st_ = sim.Run(500); EXPECT_TRUE(st_.ok()) << st_.message; }
  EXPECT_GT(sim.state().list_builds, 3u) << "the scenario should rebuild and re-order";
  std::uint64_t h = TrajectoryHash(sim.state().particles);
  const Vec3 f = sim.state().walls[d.piston].force;
  return Fnv1a(f.data(), sizeof(Vec3), h);
}

std::uint64_t PeriodicHash(int threads) {
  omp_set_num_threads(threads);
  Simulation sim(ModelFrom({{"gravity_m_s2", 0.0}}), PeriodicCloud(2000, 13));
  { const StepStatus st_ = sim.Run(600); EXPECT_TRUE(st_.ok()) << st_.message; }
  return TrajectoryHash(sim.state().particles);
}

TEST(Determinism, DieTrajectoryHashIsTheSameWithOneAndTwoThreads) {
  const std::uint64_t one = DieHash(1), two = DieHash(2), three = DieHash(3);
  EXPECT_EQ(one, two);
  EXPECT_EQ(one, three);
}

TEST(Determinism, PeriodicTrajectoryHashIsTheSameWithOneAndTwoThreads) {
  EXPECT_EQ(PeriodicHash(1), PeriodicHash(2));
}

}  // namespace
}  // namespace agglofit::testing
