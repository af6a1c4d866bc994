// The objective on a small tablet: zero at the parameters that made the data, an infeasible point
// recorded without stopping anything, and an interrupted fit resumed from its log without reruns.
#include <filesystem>

#include <omp.h>
#include <unistd.h>

#include "agglofit/calibration/fitters.h"
#include "agglofit/calibration/joint_objective.h"
#include "agglofit/calibration/objective.h"
#include "agglofit/calibration/parameter_space.h"
#include "fixtures/shared_tablets.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::protocol;

using namespace agglofit::calibration;

TEST(ParameterSpace, LogTransformMapsTheBoundsAndItsDerivativeIsExact) {
  const ParameterSpace s = ParameterSpace::Default();
  ASSERT_EQ(s.size(), 2u);
  ExpectRelNear(10.0, s[0].FromUnit(0.0), 1e-15, "E_b lower bound [MPa]");
  ExpectRelNear(3000.0, s[0].FromUnit(1.0), 1e-15, "E_b upper bound [MPa]");
  ExpectRelNear(std::sqrt(10.0 * 3000.0), s[0].FromUnit(0.5), 1e-14, "geometric mean in the middle");
  ExpectRelNear(0.5, s[0].ToUnit(std::sqrt(30000.0)), 1e-14, "inverse");
  // d/du (lo (hi/lo)^u) = value ln(hi/lo)
  ExpectRelNear(10.0 * std::log(100.0), s[1].DerivativeFromUnit(0.5), 1e-14, "sigma_c derivative at u = 0.5");
  nlohmann::json j = nlohmann::json::object();
  s.Apply({220.0, 12.0}, j);
  EXPECT_EQ(j["engine"]["bond"]["E_b_Pa"], 220e6);
  EXPECT_EQ(j["engine"]["bond"]["tau_c_Pa"], 12e6);  // tau_c follows sigma_c (Sec. 4.1.3)
  EXPECT_THROW(ParameterSpace::Make({"Young"}), std::invalid_argument);
}

nlohmann::json SmallTablet() { return shared::LooseScenario(); }

// The relaxed tablets of SmallTablet() at seeds 1, 3 and 4, prepared once per ctest run by the fixture
// loose_tablets (fixtures/shared_tablets.h).
std::string SharedCache() { return shared::LooseCache(); }

std::string Scratch(const std::string& name) {
  return ::testing::TempDir() + "agglofit_objective_" + name + "_" + std::to_string(getpid());
}

// This process's scratch folders (tablet caches, logs) go when the tests end.
struct ScratchCleanup : ::testing::Environment {
  void TearDown() override {
    const std::string prefix = "agglofit_objective_", suffix = "_" + std::to_string(getpid());
    for (const auto& entry : std::filesystem::directory_iterator(::testing::TempDir())) {
      const std::string name = entry.path().filename().string();
      const std::size_t at = name.rfind(suffix), end = at + suffix.size();
      if (name.rfind(prefix, 0) == 0 && at != std::string::npos && (end == name.size() || name[end] == '.'))
        std::filesystem::remove_all(entry.path());
    }
  }
};
const auto* const kCleanup = ::testing::AddGlobalTestEnvironment(new ScratchCleanup);

// The first `count` seeds that complete, in seed order; a failing seed is replaced by the next one,
// and after `count` spares the call gives up.
TEST(PrepareTablets, TakesTheFirstSeedsThatCompleteAndGivesUpAfterAsManySpares) {
  const std::vector<Tablet> t = PrepareTablets(SmallTablet(), 3, 2, SharedCache());
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].state.scenario["sample"]["seed"], 3);
  EXPECT_EQ(t[1].state.scenario["sample"]["seed"], 4);
  nlohmann::json doomed = SmallTablet();
  // Spheres at 38 MPa overlap by far more than 1 % of their radius: every compaction stops on the alarm.
  doomed["engine"]["checks"]["max_overlap_fraction"] = 0.01;
  std::vector<std::uint64_t> skipped;
  EXPECT_THROW(PrepareTablets(doomed, 5, 2, Scratch("doomed"),
                              [&](std::uint64_t seed, const std::string&) { skipped.push_back(seed); }),
               ProtocolError);
  EXPECT_EQ(skipped, (std::vector<std::uint64_t>{5, 6, 7, 8}));
}

// Three runs on two threads: two side by side, one thread each, then the third on both threads
// (rather than all three one after the other on both); an even share or twice the threads go all
// one per thread; a single run takes all threads.
TEST(RunsOnePerThread, SplitsTheRunsThatShareTheThreadsEvenlyFromTheRest) {
  const int before = omp_get_max_threads();
  omp_set_num_threads(2);
  const std::vector<std::size_t> got{RunsOnePerThread(1), RunsOnePerThread(2), RunsOnePerThread(3), RunsOnePerThread(5)};
  omp_set_num_threads(4);
  const std::vector<std::size_t> on_four{RunsOnePerThread(3), RunsOnePerThread(6), RunsOnePerThread(9)};
  omp_set_num_threads(before);
  EXPECT_EQ(got, (std::vector<std::size_t>{0, 2, 2, 5}));
  EXPECT_EQ(on_four, (std::vector<std::size_t>{0, 4, 9}));
}

// Tablets prepared one per thread report no progress, but an interruption asked on the calling thread
// (every 50 ms) stops them all: the call throws Interrupted (not a failed seed, which would be
// replaced) and leaves in the cache neither a tablet nor a half-written file.
TEST(PrepareTablets, AnInterruptionStopsThePreparationsOnEveryThread) {
  const int before = omp_get_max_threads();
  omp_set_num_threads(2);
  const bool one_per_thread = RunsOnePerThread(2) == 2;
  const std::string cache = Scratch("interrupted");
  std::filesystem::remove_all(cache);
  int asked = 0;
  std::vector<std::uint64_t> skipped;
  // Yes at the second question: the preparations are under way (filling, then compaction steps).
  EXPECT_THROW(PrepareTablets(SmallTablet(), 1, 2, cache, [&](std::uint64_t s, const std::string&) { skipped.push_back(s); },
                              {}, [&] { return ++asked >= 2; }),
               Interrupted);
  omp_set_num_threads(before);
  EXPECT_TRUE(one_per_thread) << "2 tablets on 2 threads should go one per thread";
  EXPECT_TRUE(skipped.empty());
  std::size_t entries = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(cache)) {
    const std::string name = e.path().filename().string();
    if (e.is_directory()) ++entries;
    EXPECT_EQ(name.find(".tmp."), std::string::npos) << "a half-written file: " << e.path();
    EXPECT_NE(name, "4_relaxation.ckpt") << "a tablet was finished: " << e.path();
  }
  EXPECT_EQ(entries, 2u) << "both preparations should have begun";
}

TEST(CurveObjective, IsZeroAtTheParametersThatMadeTheDataAndPositiveElsewhere) {
  const nlohmann::json sc = SmallTablet();
  Tablet t = PrepareTablet(sc, 3, SharedCache());
  const CurveSet data = shared::TwinData(t, sc["diametral"], 40);
  CurveObjective o(sc, {t}, data, ParameterSpace::Default());
  const Evaluation& at_truth = o.Evaluate({220.0, 12.0});
  ASSERT_TRUE(at_truth.ok) << at_truth.failure;
  EXPECT_EQ(at_truth.residuals.size(), 40u);
  EXPECT_LT(at_truth.cost, 1e-20);  // the same simulation, bit for bit
  const Evaluation& off = o.Evaluate({440.0, 12.0});
  ASSERT_TRUE(off.ok);
  EXPECT_GT(off.cost, 1.0);  // twice the stiffness: a visibly different curve
  EXPECT_EQ(o.simulations(), 2u);
  o.Evaluate({220.0, 12.0});
  EXPECT_EQ(o.simulations(), 2u) << "a repeated point must come from the cache";
  // The prepared tablet is reused, not made again.
  const Tablet again = PrepareTablet(sc, 3, SharedCache());
  EXPECT_EQ(again.checkpoint, t.checkpoint);
}

TEST(CurveObjective, AnUnstablePointIsInfeasibleAndTheLogResumesWithoutReruns) {
  const nlohmann::json sc = SmallTablet();
  Tablet t = PrepareTablet(sc, 3, SharedCache());
  const CurveSet data = shared::TwinData(t, sc["diametral"], 40);
  ParameterSpace space = ParameterSpace::Default();
  space[0].hi = 1e9;  // MPa: bonds so stiff that the time step guard refuses the run
  ObjectiveOptions opt;
  opt.log_path = Scratch("log") + ".jsonl";
  std::filesystem::remove(opt.log_path);
  {
    CurveObjective o(sc, {t}, data, space, opt);
    const Evaluation& bad = o.Evaluate({1e9, 12.0});
    EXPECT_FALSE(bad.ok);
    EXPECT_NE(bad.failure.find("time step"), std::string::npos) << bad.failure;
    EXPECT_TRUE(o.Evaluate({220.0, 12.0}).ok);
    EXPECT_EQ(o.simulations(), 2u);
  }
  CurveObjective resumed(sc, {t}, data, space, opt);
  EXPECT_EQ(resumed.evaluations(), 2u);
  EXPECT_FALSE(resumed.Evaluate({1e9, 12.0}).ok);
  EXPECT_LT(resumed.Evaluate({220.0, 12.0}).cost, 1e-20);
  EXPECT_EQ(resumed.simulations(), 0u) << "finished evaluations must not run again";
  // Another data set does not pick up this log's entries.
  CurveSet other = data;
  other.mean[0] *= 1.5;
  CurveObjective different(sc, {t}, other, space, opt);
  EXPECT_EQ(different.evaluations(), 0u);
}

// A fit rerun on the log of a finished one (a job resumed after a kill) asks for the same points in
// the same order, each counted against its budget as in the first fit, so it ends at the same
// parameters after the same evaluations, with no DEM run and nothing added to the log. A budget that
// counted only new runs would let the rerun go on past the first fit's end.
TEST(CurveObjective, AFitRerunOnItsLogTakesTheSameStepsWithoutARun) {
  const nlohmann::json sc = SmallTablet();
  const Tablet t = PrepareTablet(sc, 3, SharedCache());
  const CurveSet data = shared::TwinData(t, sc["diametral"], 20);
  for (const std::string method : {"ceres", "nlopt"}) {
    SCOPED_TRACE(method);
    ObjectiveOptions opt;
    opt.log_path = Scratch("refit_" + method) + ".jsonl";
    std::filesystem::remove(opt.log_path);
    FitOptions fo;
    fo.method = method;
    fo.max_evaluations = 3;
    CurveObjective first_objective(sc, {t}, data, ParameterSpace::Default(), opt);
    const FitResult first = Fit(first_objective, fo);
    ASSERT_GE(first_objective.simulations(), 3u);
    const std::string log = ReadTextFile(opt.log_path);
    CurveObjective again(sc, {t}, data, ParameterSpace::Default(), opt);
    const FitResult second = Fit(again, fo);
    EXPECT_EQ(again.simulations(), 0u) << "the rerun ran the DEM";
    EXPECT_EQ(ReadTextFile(opt.log_path), log);
    EXPECT_EQ(second.values, first.values);
    EXPECT_EQ(nlohmann::json(second.sigma).dump(), nlohmann::json(first.sigma).dump());  // NaN: null
    EXPECT_EQ(second.evaluations, first.evaluations);
    EXPECT_EQ(second.cost, first.cost);
  }
}

// Two conditions sharing the parameters: the joint residual vector is the two parts' end to end, its
// cost their sum, its packing scatter block-diagonal with each part's own block, and a joint
// objective over logs that hold a point counts that point as evaluated without running it.
TEST(JointObjective, ConcatenatesItsConditionsAndKeepsTheirScatterApart) {
  const nlohmann::json sc = SmallTablet();
  const std::vector<Tablet> t = PrepareTablets(sc, 3, 2, SharedCache());
  const CurveSet a = shared::TwinData(t[0], sc["diametral"], 40), b = shared::TwinData(t[1], sc["diametral"], 40);
  ObjectiveOptions opt;
  opt.log_path = Scratch("joint") + ".jsonl";
  std::filesystem::remove(opt.log_path);
  auto make = [&] {
    std::vector<std::unique_ptr<CurveObjective>> parts;
    parts.push_back(std::make_unique<CurveObjective>(sc, t, a, ParameterSpace::Default(), opt));
    parts.push_back(std::make_unique<CurveObjective>(sc, t, b, ParameterSpace::Default(), opt));
    return JointObjective({"first", "second"}, std::move(parts));
  };
  {
    JointObjective j = make();
    const Evaluation& e = j.Evaluate({300.0, 12.0});
    ASSERT_TRUE(e.ok) << e.failure;
    const Evaluation& pa = j.part(0).Evaluate({300.0, 12.0});
    const Evaluation& pb = j.part(1).Evaluate({300.0, 12.0});
    ASSERT_EQ(e.residuals.size(), pa.residuals.size() + pb.residuals.size());
    EXPECT_EQ(j.offset(1), pa.residuals.size());
    for (std::size_t i = 0; i < pa.residuals.size(); ++i) EXPECT_EQ(e.residuals[i], pa.residuals[i]);
    for (std::size_t i = 0; i < pb.residuals.size(); ++i) EXPECT_EQ(e.residuals[j.offset(1) + i], pb.residuals[i]);
    EXPECT_DOUBLE_EQ(pa.cost + pb.cost, e.cost);
    const auto S = j.PackingScatter(e);
    const auto Sa = j.part(0).PackingScatter(pa), Sb = j.part(1).PackingScatter(pb);
    ASSERT_TRUE(S && Sa && Sb);  // one curve and two tablets each: scatter measured
    const auto m = static_cast<Eigen::Index>(pa.residuals.size());
    EXPECT_EQ(0.0, S->block(0, m, m, m).cwiseAbs().maxCoeff()) << "independent conditions do not covary";
    EXPECT_EQ(0.0, (S->block(0, 0, m, m) - *Sa).cwiseAbs().maxCoeff());
    EXPECT_EQ(0.0, (S->block(m, m, m, m) - *Sb).cwiseAbs().maxCoeff());
    EXPECT_GT(Sa->trace(), 0.0) << "two packings differ";
    EXPECT_EQ(j.evaluations(), 1u);
    EXPECT_EQ(j.simulations(), 4u);  // two tablets in each condition
  }
  JointObjective resumed = make();
  EXPECT_EQ(resumed.evaluations(), 1u) << "the point both logs hold counts as evaluated";
  EXPECT_TRUE(resumed.Cached({300.0, 12.0}));
  resumed.Evaluate({300.0, 12.0});
  EXPECT_EQ(resumed.simulations(), 0u);
}

}  // namespace
}  // namespace agglofit::testing
