// The command line on bad input: each mistake is refused before any tablet is prepared, with a
// message that names the file, the path or the flag, and no command prints NaN for a result.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <sys/stat.h>
#include <sys/wait.h>

#include "run_agglofit.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

// 40 rows, dL/D 0.0005 apart: a rise to 1 MPa at dL/D 0.01, then a fall (classifiable).
std::string GoodCurve() {
  std::string s = "dLD,sigma1_MPa\n";
  for (int k = 1; k <= 40; ++k) s += std::to_string(0.0005 * k) + "," + std::to_string(k <= 20 ? 0.05 * k : 0.05 * (40 - k) + 0.1) + "\n";
  return WriteScratchFile("good.csv", s);
}

// 40 rows that only fall: the peak is at the first point.
std::string FallingCurve() {
  std::string s = "dLD,sigma1_MPa\n";
  for (int k = 1; k <= 40; ++k) s += std::to_string(0.0005 * k) + "," + std::to_string(1.0 - 0.02 * k) + "\n";
  return WriteScratchFile("falling.csv", s);
}

bool Contains(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

// The flags that keep a fit's files in this test's scratch space.
std::string FitPlaces(const std::string& tag) {
  return "--cache " + ScratchPath(tag + "_cache") + " --out " + ScratchPath(tag + "_out");
}

TEST(CommandLine, EvaluationBudgetsMustBePositive) {
  const std::string curve = GoodCurve();
  for (const std::string v : {"-1", "0"}) {
    const CommandResult r = RunAgglofit("fit --curves " + curve + " --max-evaluations " + v + " " + FitPlaces("budget"));
    EXPECT_NE(r.status, 0) << v << ": " << r.output;
    EXPECT_TRUE(Contains(r.output, "--max-evaluations")) << r.output;
  }
  const CommandResult g = RunAgglofit("fit --curves " + curve + " --global-evaluations -1 " + FitPlaces("budget"));
  EXPECT_NE(g.status, 0) << g.output;
  EXPECT_TRUE(Contains(g.output, "--global-evaluations")) << g.output;
  EXPECT_FALSE(std::filesystem::exists(ScratchPath("budget_cache")));
}

TEST(CommandLine, FitParametersAreCheckedBeforeAnyTabletIsPrepared) {
  const std::string curve = GoodCurve();
  struct Case {
    std::string parameters, expected;
  };
  for (const Case& c : {Case{"foo", "unknown fit parameter 'foo'"}, Case{"E_b,E_b", "'E_b' is given twice"},
                        Case{"E_b,engine.bond.E_b_Pa:1e8:3e8", "'E_b' is given twice"},  // by its scenario key
                        Case{"E_b,engine.bond.E_bb_Pa:1e8:3e8", "$.engine.bond.E_bb_Pa: unknown key"}}) {
    const CommandResult r = RunAgglofit("fit --curves " + curve + " --parameters " + c.parameters + " " + FitPlaces("params"));
    EXPECT_NE(r.status, 0) << c.parameters << ": " << r.output;
    EXPECT_TRUE(Contains(r.output, c.expected)) << c.parameters << ": " << r.output;
    EXPECT_FALSE(std::filesystem::exists(ScratchPath("params_cache"))) << c.parameters << ": a tablet was prepared";
  }
}

// gap-check's made-case conditions: a setting the scenario does not know, or curves listed (the
// harness makes them), are refused with the file and the JSON path before any case is made.
TEST(CommandLine, GapCheckConditionsAreCheckedBeforeAnyCaseIsMade) {
  struct Case {
    std::string file, expected;
  };
  for (const Case& c : {Case{R"({"conditions": [{"name": "a", "set": {"compaction.sigma_zz_Pa": 7e7}}]})",
                             "/conditions/0/set: $.compaction.sigma_zz_Pa: unknown key"},
                        Case{R"({"conditions": [{"name": "a", "curves": ["x.csv"]}]})", "/conditions/0/curves: gap-check makes"}}) {
    const std::string f = WriteScratchFile("harness_conditions.json", c.file);
    const CommandResult r = RunAgglofit("gap-check --conditions " + f + " --cache " + ScratchPath("gc_cache") + " --out " +
                                        ScratchPath("gc_out"));
    EXPECT_NE(r.status, 0) << r.output;
    EXPECT_TRUE(Contains(r.output, f + ": " + c.expected)) << r.output;
    EXPECT_FALSE(std::filesystem::exists(ScratchPath("gc_cache"))) << "a tablet was prepared";
  }
}

TEST(CommandLine, ClassifyNeverPrintsNaN) {
  const std::string good = GoodCurve(), falling = FallingCurve();
  const CommandResult one = RunAgglofit("classify " + falling);
  EXPECT_NE(one.status, 0) << one.output;
  EXPECT_TRUE(Contains(one.output, "falling.csv: unclassifiable")) << one.output;
  EXPECT_FALSE(Contains(one.output, "nan")) << one.output;
  // With a good curve beside it, the bad one is left out of the combined call, which is the good one's.
  for (const std::string json : {"", " --json"}) {
    const CommandResult two = RunAgglofit("classify " + falling + " " + good + json);
    EXPECT_EQ(two.status, 0) << two.output;
    EXPECT_FALSE(Contains(two.output, "nan")) << two.output;
    EXPECT_TRUE(Contains(two.output, "unclassifiable")) << two.output;
    if (json.empty()) EXPECT_TRUE(Contains(two.output, "all 1 curves")) << two.output;
    else EXPECT_TRUE(Contains(two.output, "\"curves\": 1")) << two.output;
  }
}

// train-rule on the shipped 10,000-particle Fig. 11 exemplars: the thresholds it writes are the
// midpoints of the features that classify reports for the same curves, and classify --rule reads them.
TEST(CommandLine, TrainRuleCentresOnTheFeaturesClassifyReportsAndClassifyReadsTheRule) {
  const std::string dir = std::string(AGGLOFIT_SOURCE_DIR) + "/data/twins/fig11_N10000/";
  std::string brittle, semi;
  for (int k = 1; k <= 3; ++k) {
    brittle += " " + dir + "brittle/replicate_" + std::to_string(k) + ".csv";
    semi += " " + dir + "semi_brittle/replicate_" + std::to_string(k) + ".csv";
  }
  const std::string rule = ScratchPath("rule.json");
  const CommandResult train = RunAgglofit("train-rule --brittle" + brittle + " --semi-brittle" + semi + " --out " + rule);
  ASSERT_EQ(train.status, 0) << train.output;
  auto mean_of = [](const std::string& files, const char* feature) {
    const CommandResult c = RunAgglofit("classify" + files + " --json");
    const nlohmann::json j = nlohmann::json::parse(c.output.substr(c.output.find('{')));
    double sum = 0.0;
    for (const nlohmann::json& curve : j["curves"]) sum += curve["features"][feature].get<double>();
    return sum / static_cast<double>(j["curves"].size());
  };
  const nlohmann::json written = ReadJsonFile(rule);
  EXPECT_NEAR(written["brittle_drop"].get<double>(),
              0.5 * (mean_of(brittle, "steepest_drop") + mean_of(semi, "steepest_drop")), 1e-9);
  EXPECT_NEAR(written["brittle_roundness"].get<double>(),
              0.5 * (mean_of(brittle, "peak_roundness") + mean_of(semi, "peak_roundness")), 1e-9);
  EXPECT_EQ(written["training"]["brittle"].size(), 3u);
  const CommandResult with_rule = RunAgglofit("classify" + semi + " --rule " + rule);
  EXPECT_EQ(with_rule.status, 0) << with_rule.output;
  // One exemplar of a class is no spread: refused with the reason.
  const CommandResult one = RunAgglofit("train-rule --brittle " + dir + "brittle/replicate_1.csv --semi-brittle" + semi +
                                        " --out " + ScratchPath("one.json"));
  EXPECT_NE(one.status, 0) << one.output;
  EXPECT_TRUE(Contains(one.output, "measured on 1 brittle and 3 semi-brittle exemplars")) << one.output;
  // A rule file with a misspelt key names the file and the key.
  const std::string bad = WriteScratchFile("bad_rule.json", R"({"brittle_dorp": 0.3})");
  const CommandResult misspelt = RunAgglofit("classify" + semi + " --rule " + bad);
  EXPECT_NE(misspelt.status, 0) << misspelt.output;
  EXPECT_TRUE(Contains(misspelt.output, "bad_rule.json: $.brittle_dorp: not a field of the breakage rule")) << misspelt.output;
}

TEST(CommandLine, CharacteriseRefusesAnUnclassifiableDataMeanBeforeAnyTablet) {
  const CommandResult r = RunAgglofit("characterise " + FallingCurve() + " --facts " + std::string(AGGLOFIT_SOURCE_DIR) +
                              "/data/paper_facts.json " + FitPlaces("char"));
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_TRUE(Contains(r.output, "unclassifiable")) << r.output;
  EXPECT_FALSE(std::filesystem::exists(ScratchPath("char_cache")));
}

TEST(CommandLine, CharacteriseFactsOnAWrongFileNameIt) {
  // The shipped facts with one variant's sigma_f cut to a single number (it is [mean, sd]).
  nlohmann::json facts = ReadJsonFile(std::string(AGGLOFIT_SOURCE_DIR) + "/data/paper_facts.json");
  facts["variants_153_MPa"]["rows"][1]["sigma_f_MPa"] = {0.51};
  const std::string wrong = WriteScratchFile("wrong_facts.json", facts.dump());
  const CommandResult r = RunAgglofit("characterise " + GoodCurve() + " --facts " + wrong + " " + FitPlaces("facts"));
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_TRUE(Contains(r.output, "wrong_facts.json: $.variants_153_MPa.rows[1].sigma_f_MPa: got [0.51]")) << r.output;
  EXPECT_FALSE(std::filesystem::exists(ScratchPath("facts_cache")));
}

TEST(CommandLine, ATimeStepAboveTheBoundNamesTheFileAndThePath) {
  // 1e-4 s is ten times the stability bound of the default sample (1e-5 s).
  const std::string config =
      WriteScratchFile("dt_cfg.json", R"({"engine": {"time_step_s": 1e-4}, "sample": {"particles": 100}})");
  const CommandResult r = RunAgglofit("simulate " + config + " --quiet --no-vtk --out " + ScratchPath("dt_out"));
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_TRUE(Contains(r.output, "dt_cfg.json: $.engine.time_step_s: time step")) << r.output;
}

TEST(CommandLine, AFifoGivenAsACurveIsRefusedNotWaitedOn) {
  const std::string fifo = ScratchPath("curve_fifo.csv");
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const CommandResult r = RunAgglofit("classify " + fifo);  // without the check: blocked until `timeout` kills it
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_TRUE(Contains(r.output, "curve_fifo.csv: is a FIFO (named pipe); expected a regular file")) << r.output;
  std::filesystem::remove(fifo);
}

}  // namespace
}  // namespace agglofit::testing
