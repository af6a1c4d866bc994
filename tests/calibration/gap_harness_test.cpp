// The withheld-effect harness in small (calibration/gap/harness.h): three effects at one hidden
// strength each and one effect-free case, on the shared 1,000-particle twin tablets (the "lab" from
// packing seeds 17 on, the diagnosis on seeds 1 and 2), diagnosed blind and scored against the truth.
// What this checks is the diagnosis's safety: effect-free data get "none" and no case gets a wrong
// effect (on one condition most effects are absorbed by E_b and sigma_c, and "none" is the safe
// answer), within the evaluation budget. At this size (2 fitted replicates, 2 tablets) the packing
// noise hides even a seating toe, which the full harness (9 replicates, README) names every time.
#include <algorithm>
#include <filesystem>
#include <fstream>


#include "agglofit/calibration/curves.h"
#include "agglofit/calibration/gap/harness.h"
#include "fixtures/shared_tablets.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

namespace fs = std::filesystem;
using namespace agglofit::calibration::gap;

// One tablet cache holding both twin groups' tablets (links, no copies).
std::string JoinedCache(const std::string& dir) {
  fs::create_directories(dir);
  for (const shared::TwinGroup& g : {shared::kTwinPackings, shared::kTwinLab})
    for (const auto& e : fs::directory_iterator(g.Cache()))
      if (e.is_directory() && !fs::exists(dir + "/" + e.path().filename().string()))
        fs::create_directory_symlink(fs::absolute(e.path()), dir + "/" + e.path().filename().string());
  return dir;
}

TEST(GapCheck, ASmallHarnessNamesNoWrongEffectAndNoneOnEffectFreeData) {
  const std::string d = ScratchPath("gap_check");
  fs::remove_all(d);
  HarnessJob job;
  job.diagnosis.scenario = HarnessScenario();
  job.diagnosis.cache = JoinedCache(d + "/tablets");
  job.diagnosis.candidates = {"seating", "machine_compliance", "contact_adhesion", "bond_strength_spread"};
  job.diagnosis.base_evaluations = 10;
  job.diagnosis.refit_candidates = 1;
  job.diagnosis.refit_evaluations = 8;
  job.effects = {"seating", "machine_compliance", "contact_adhesion"};
  job.strengths = 1;
  job.null_cases = 1;
  job.replicates = 3;  // 2 fitted, 1 held out; the diagnosis runs 2 tablets
  job.lab_first_seed = shared::kTwinLab.first_seed;
  job.seeds_per_case = 4;
  job.out = d + "/out";
  MakeCases(job, d + "/cases");
  const nlohmann::json score = ScoreCases(job, d + "/cases", {});
  const nlohmann::json& t = score.at("totals");
  EXPECT_EQ(t.at("null_cases"), 1);
  EXPECT_EQ(t.at("none_correct"), 1) << "effect-free data must get \"none\": " << score.dump(1);
  EXPECT_EQ(t.at("effect_cases"), 3);
  for (const nlohmann::json& row : score.at("cases")) {
    const std::string verdict = row.at("verdict"), truth = row.at("truth");
    EXPECT_TRUE(verdict == truth || verdict == "none") << row.at("case") << ": a wrong effect, " << verdict;
  }
  EXPECT_LE(t.at("most_evaluations_beyond_base").get<int>(), 60);
  fs::remove_all(d);
}

// Made cases under two compaction pressures: a conditions.json that the diagnosis reads with the
// case's curves, each condition on packings of its own, and the curves of the tablets compacted at
// 153 MPa stronger than those at 76 MPa (the paper's Fig. 13: sigma_f rises with sigma_z).
TEST(GapCheck, MadeCasesUnderSeveralConditionsCarryTheirConditionsAndEachItsOwnTablets) {
  const std::string d = ScratchPath("gap_conditions");
  fs::remove_all(d);
  HarnessJob job;
  job.diagnosis.scenario = HarnessScenario();
  job.diagnosis.cache = JoinedCache(d + "/tablets");
  job.conditions = {Condition{"153MPa", nlohmann::json::object(), {}}, Condition{"76MPa", {{"compaction.sigma_z_Pa", 76e6}}, {}}};
  job.held_out = "76MPa";
  job.strengths = 0;  // the effect-free case alone
  job.null_cases = 1;
  job.replicates = 2;
  job.lab_first_seed = shared::kTwinLab.first_seed;
  job.seeds_per_case = 8;  // 153 MPa from seed 17 on (the shared lab tablets), 76 MPa from 21 on
  MakeCases(job, d + "/cases");
  const std::string c = d + "/cases/none_1";
  std::vector<std::string> curves;
  for (const auto& f : fs::directory_iterator(c))
    if (f.path().extension() == ".csv") curves.push_back(f.path().string());
  ASSERT_EQ(curves.size(), 4u);
  const ConditionsFile f = ReadConditions(c + "/conditions.json", curves);  // each curve in exactly one condition
  ASSERT_EQ(f.conditions.size(), 2u);
  EXPECT_EQ(f.held_out, "76MPa");
  EXPECT_EQ(f.conditions[1].set["compaction.sigma_z_Pa"], 76e6);
  const nlohmann::json truth = nlohmann::json::parse(std::ifstream(c + "/truth.json"));
  for (const auto& s : truth.at("packing_seeds").at("153MPa")) EXPECT_LT(s.get<int>(), 21);
  for (const auto& s : truth.at("packing_seeds").at("76MPa")) EXPECT_GE(s.get<int>(), 21);
  double peak[2] = {0.0, 0.0};
  for (std::size_t k = 0; k < 2; ++k)
    for (const std::string& file : f.conditions[k].curves) {
      std::vector<std::string> warnings;
      for (const calibration::Curve& curve : calibration::ReadCurves(file, {}, warnings))
        peak[k] += *std::max_element(curve.sigma1.begin(), curve.sigma1.end()) / 2.0;
    }
  EXPECT_GT(peak[0], 1.3 * peak[1]) << "mean sigma_f at 153 MPa " << peak[0] << " Pa, at 76 MPa " << peak[1] << " Pa";
  fs::remove_all(d);
}

// The scorer's reference, the model that made a case run without a fit (MisfitOfModel): on the very
// packings of the fitted lab curves it reproduces them, so it leaves no misfit at all (the engine is
// deterministic); the base model on the same packings, which lacks the case's seating toe, leaves
// one; and the held-out replicate, another packing, is missed by its packing scatter.
TEST(GapCheck, TheTrueModelOnTheLabsOwnPackingsLeavesNoMisfitAndTheBaseModelDoes) {
  const std::string d = ScratchPath("gap_truth");
  fs::remove_all(d);
  HarnessJob job;
  job.diagnosis.scenario = HarnessScenario();
  job.diagnosis.cache = JoinedCache(d + "/tablets");
  job.effects = {"seating"};
  job.strengths = 1;
  job.null_cases = 0;
  job.replicates = 3;  // 2 fitted, 1 held out
  job.lab_first_seed = shared::kTwinLab.first_seed;
  job.seeds_per_case = 6;
  MakeCases(job, d + "/cases");
  const std::string c = d + "/cases/seating_1";
  const nlohmann::json truth = nlohmann::json::parse(std::ifstream(c + "/truth.json"));
  ASSERT_EQ(truth.at("base").at("E_b_MPa"), 220.0);
  ASSERT_EQ(truth.at("packing_seeds").size(), 3u);
  GapJob g = job.diagnosis;
  std::vector<std::string> curves;
  for (const auto& f : fs::directory_iterator(c))
    if (f.path().extension() == ".csv") curves.push_back(f.path().string());
  std::sort(curves.begin(), curves.end());  // replicate_1, _2 fitted, _3 held out (HeldReplicates)
  g.conditions = {Condition{"all", nlohmann::json::object(), curves}};
  g.tablet_seeds = {truth["packing_seeds"][0].get<std::uint64_t>(), truth["packing_seeds"][1].get<std::uint64_t>()};
  const std::vector<double> bonds = {220.0, 12.0};
  const ModelMisfit with = MisfitOfModel(g, {{"seating", truth.at("parameters")}}, bonds);
  const ModelMisfit without = MisfitOfModel(g, nlohmann::json::object(), bonds);
  ASSERT_TRUE(with.ok) << with.failure;
  ASSERT_TRUE(without.ok) << without.failure;
  // The curves' CSV holds 9 significant digits: a residual of 1e-9 of the stress over its weight.
  EXPECT_LT(with.fitted, 1e-6) << "the true model on the lab's own packings";
  EXPECT_GT(without.fitted, 0.5) << "the base model misses the seating toe by more than half a weight";
  ASSERT_TRUE(with.held_out.has_value());
  EXPECT_GT(*with.held_out, 0.05) << "another packing is not reproduced";
  fs::remove_all(d);
}

}  // namespace
}  // namespace agglofit::testing
