// The result does not depend on the number of threads, bit for bit; and the runs compared do take
// the engine's parallel path with the threads asked for.
#include <omp.h>

#include <memory>

#include "agglofit/engine/observables.h"
#include "agglofit/engine/parallel.h"
#include "scenarios.h"

namespace agglofit::testing {
namespace {

// The team size the engine's loops get for `items` items with `threads` asked for: a parallel region
// under the engine's own condition (parallel.h), run with the same settings.
int TeamSizeFor(std::int64_t items) {
  int team = 0;
#pragma omp parallel if (items >= kParallelMin)
  {
#pragma omp single
    team = omp_get_num_threads();
  }
  return team;
}

// Asks for `threads` threads for the engine's loops (no dynamic adjustment: the team is that size).
void UseThreads(int threads) {
  omp_set_dynamic(0);
  omp_set_num_threads(threads);
}

// The run's state passes every condition of the engine's parallel loops: enough particles for the
// per-particle loops, enough candidate pairs and more than one strip for the contact pass, and a team
// of the requested size under those conditions.
void ExpectParallelPath(const State& s, int threads) {
  const auto particles = static_cast<std::int64_t>(s.particles.size());
  const auto pairs = static_cast<std::int64_t>(s.pairs.size());
  const std::size_t strips = s.pairs.schedule.strip_start.size() - 1;
  EXPECT_GE(particles, kParallelMin) << "the per-particle loops would run on one thread";
  EXPECT_GE(pairs, kParallelMin) << "the contact pass would run on one thread";
  EXPECT_GT(strips, 1u) << "one strip: the contact pass would run on one thread";
  EXPECT_EQ(TeamSizeFor(particles), threads) << "particle loops";
  EXPECT_EQ(TeamSizeFor(pairs), threads) << "contact pass";
}

std::uint64_t DieHash(int threads) {
  UseThreads(threads);
  DieScenario d = SmallDie(700, 21);
  Simulation sim(d.model, std::move(d.state));
  { const StepStatus st_ = sim.Run(1500); EXPECT_TRUE(st_.ok()) << st_.message; }
  EXPECT_GT(CountTouchingPairs(sim.state()), 300u) << "the scenario should bring the particles into contact";
  ExpectParallelPath(sim.state(), threads);
  EXPECT_GT(sim.FormBonds().bonds, 0u) << "the bond loop should have work";
  sim.mutable_state().walls[d.piston].velocity = Vec3(0, 0, -0.1);
  { const StepStatus st_ = sim.Run(500); EXPECT_TRUE(st_.ok()) << st_.message; }
  EXPECT_GT(sim.state().list_builds, 3u) << "the scenario should rebuild and re-order";
  ExpectParallelPath(sim.state(), threads);
  std::uint64_t h = TrajectoryHash(sim.state().particles);
  const Vec3 f = sim.state().walls[d.piston].force;
  return Fnv1a(f.data(), sizeof(Vec3), h);
}

std::uint64_t PeriodicHash(int threads) {
  UseThreads(threads);
  Simulation sim(ModelFrom({{"gravity_m_s2", 0.0}}), PeriodicCloud(2000, 13));
  { const StepStatus st_ = sim.Run(600); EXPECT_TRUE(st_.ok()) << st_.message; }
  ExpectParallelPath(sim.state(), threads);
  return TrajectoryHash(sim.state().particles);
}

// Says it adds bond loads and adds none: the bond pass then stores each bond's j side for the
// particle pass, which otherwise recomputes it from the bond's record.
class StoredJSides final : public BondHooks {
 public:
  bool AddsLoads() const override { return true; }
};

std::uint64_t BondedDieHash(bool stored_j_sides) {
  UseThreads(2);
  DieScenario d = SmallDie(700, 21);
  Simulation sim(d.model, std::move(d.state));
  { const StepStatus st_ = sim.Run(1500); EXPECT_TRUE(st_.ok()) << st_.message; }
  EXPECT_GT(sim.FormBonds().bonds, 300u) << "the particle pass should gather many bonds";
  Model m = sim.model();
  if (stored_j_sides) m.bond.hooks.push_back(std::make_shared<StoredJSides>());
  else m.stored_bond_j_sides_max_bytes = 0;  // these few bonds would be stored otherwise
  sim.SetModel(m);
  sim.mutable_state().walls[d.piston].velocity = Vec3(0, 0, -0.1);
  { const StepStatus st_ = sim.Run(500); EXPECT_TRUE(st_.ok()) << st_.message; }
  EXPECT_EQ(sim.state().bonds.force_on_j.size(), stored_j_sides ? sim.state().bonds.size() : 0u);
  EXPECT_GT(sim.state().bonds.CountIntact(), 0u);
  std::uint64_t h = TrajectoryHash(sim.state().particles);
  const Vec3 f = sim.state().walls[d.piston].force;
  return Fnv1a(f.data(), sizeof(Vec3), h);
}

// The j side recomputed from the record is the load the bond pass applied, mirrored, bit for bit.
TEST(Determinism, BondedRunIsTheSameWhetherTheBondsJSidesAreStoredOrRecomputed) {
  const int before = omp_get_max_threads();
  const std::uint64_t recomputed = BondedDieHash(false), stored = BondedDieHash(true);
  omp_set_num_threads(before);
  EXPECT_EQ(recomputed, stored);
}

TEST(Determinism, DieTrajectoryHashIsTheSameWithOneTwoAndThreeThreads) {
  const int before = omp_get_max_threads();
  const std::uint64_t one = DieHash(1), two = DieHash(2), three = DieHash(3);
  omp_set_num_threads(before);
  EXPECT_EQ(one, two);
  EXPECT_EQ(one, three);
}

TEST(Determinism, PeriodicTrajectoryHashIsTheSameWithOneAndTwoThreads) {
  const int before = omp_get_max_threads();
  const std::uint64_t one = PeriodicHash(1), two = PeriodicHash(2);
  omp_set_num_threads(before);
  EXPECT_EQ(one, two);
}

}  // namespace
}  // namespace agglofit::testing
