// The gap diagnosis's inputs (calibration/gap/diagnosis.h, harness.h): the conditions file and its
// errors, unknown effects, the harness's case folders, and the probe that makes an effect visible.
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "agglofit/calibration/gap/diagnosis.h"
#include "agglofit/calibration/gap/harness.h"
#include "agglofit/protocol/effects/effect.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

namespace fs = std::filesystem;
using namespace agglofit::calibration::gap;

std::string FreshScratchDir(const std::string& name) {
  const std::string d = ::testing::TempDir() + "agglofit_gap_" + name + "_" + std::to_string(getpid());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void Write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// The message of the std::invalid_argument that `f` throws ("" when it throws none).
template <class F>
std::string Error(F f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(GapConditions, ReadsConditionsWithPathsRelativeToTheFileAndTheHeldOutOne) {
  const std::string d = FreshScratchDir("conditions");
  Write(d + "/c.json", R"({"conditions": [
      {"name": "38MPa", "set": {"compaction.sigma_z_Pa": 38e6}, "curves": ["a.csv"]},
      {"name": "153MPa", "curves": ["b.csv", "c.csv"]}], "held_out": "38MPa"})");
  const ConditionsFile f = ReadConditions(d + "/c.json", {d + "/a.csv", d + "/b.csv", d + "/c.csv"});
  ASSERT_EQ(f.conditions.size(), 2u);
  EXPECT_EQ(f.conditions[0].name, "38MPa");
  EXPECT_EQ(f.conditions[0].set["compaction.sigma_z_Pa"], 38e6);
  EXPECT_EQ(f.conditions[1].curves, (std::vector<std::string>{d + "/b.csv", d + "/c.csv"}));
  EXPECT_TRUE(f.conditions[1].set.empty());
  EXPECT_EQ(f.held_out, "38MPa");
}

TEST(GapConditions, ErrorsNameTheFileThePathAndWhatWasExpected) {
  const std::string d = FreshScratchDir("conditions_bad");
  auto error_of = [&](const std::string& text, std::vector<std::string> curves = {}) {
    Write(d + "/c.json", text);
    return Error([&] { ReadConditions(d + "/c.json", curves); });
  };
  EXPECT_NE(error_of(R"({"conditions": []})").find(d + "/c.json: /conditions: expected a non-empty array"), std::string::npos);
  EXPECT_NE(error_of(R"({"conditions": [{"name": "x"}]})").find("/conditions/0/curves"), std::string::npos);
  EXPECT_NE(error_of(R"({"conditions": [{"name": "x", "curves": ["a.csv"]}], "held_out": "y"})").find("'y' names no condition"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"conditions": [{"name": "x", "curves": ["a.csv"]}, {"name": "x", "curves": ["b.csv"]}]})")
                .find("names two conditions"),
            std::string::npos);
  // With the command line's curves: each in exactly one condition.
  EXPECT_NE(error_of(R"({"conditions": [{"name": "x", "curves": ["a.csv"]}]})", {d + "/a.csv", d + "/b.csv"})
                .find(d + "/b.csv' is in 0 conditions"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"conditions": [{"name": "x", "curves": ["z.csv"]}]})", {d + "/a.csv"}).find("not among the curves"),
            std::string::npos);
  EXPECT_NE(error_of("{not json").find(d + "/c.json: not valid JSON"), std::string::npos) << error_of("{not json");
  EXPECT_NE(error_of(R"({"conditions": [], "conditions": []})").find("duplicate key"), std::string::npos);
}

TEST(GapDiagnosis, AnUnknownEffectIsRefusedBeforeAnyWorkAndTheKnownOnesAreListed) {
  GapJob job;
  job.conditions = {Condition{"all", nlohmann::json::object(), {"/nonexistent.csv"}}};
  job.candidates = {"seating", "warp_drive"};
  const std::string e = Error([&] { RunGap(job); });
  EXPECT_NE(e.find("unknown effect 'warp_drive'"), std::string::npos) << e;
  for (const protocol::EffectSpec& spec : protocol::EffectRegistry()) EXPECT_NE(e.find(spec.name), std::string::npos) << spec.name;
}

TEST(GapHarness, ACaseWithoutCurvesOrWithAMalformedTruthIsAnErrorNamingTheFile) {
  const std::string d = FreshScratchDir("cases");
  HarnessJob job;
  job.out = d + "/out";
  fs::create_directories(d + "/cases/empty");
  Write(d + "/cases/empty/truth.json", R"({"effect": "none"})");
  EXPECT_NE(Error([&] { ScoreCases(job, d + "/cases", {}); }).find(d + "/cases/empty: a case folder needs its curves"),
            std::string::npos);
  fs::remove_all(d + "/cases/empty");
  fs::create_directories(d + "/cases/bad");
  Write(d + "/cases/bad/replicate_1.csv", "dLD,sigma1_MPa\n0,0\n0.01,1\n");
  Write(d + "/cases/bad/truth.json", R"({"effect": 3})");
  EXPECT_NE(Error([&] { ScoreCases(job, d + "/cases", {}); }).find(d + "/cases/bad/truth.json: $.effect"), std::string::npos);
  Write(d + "/cases/bad/truth.json", R"({"effect": "warp_drive"})");
  EXPECT_NE(Error([&] { ScoreCases(job, d + "/cases", {}); }).find("'warp_drive' is no effect"), std::string::npos);
  fs::remove(d + "/cases/bad/truth.json");
  EXPECT_NE(Error([&] { ScoreCases(job, d + "/cases", {}); }).find("needs its truth.json"), std::string::npos);
}

TEST(GapProbe, TheComplianceProbeMovesThePeakByATenthOfItsStrain) {
  // P_peak = sigma pi (D / 2) t; the probe's machine deflects by P / k = 0.1 dLD_peak D.
  const protocol::EffectSpec* spec = protocol::FindEffect("machine_compliance");
  ASSERT_NE(spec, nullptr);
  protocol::ProbeContext c;
  c.peak_sigma1_Pa = 0.8e6;
  c.peak_dLD = 0.04;
  c.diameter_m = 6e-4;
  c.thickness_m = 3e-4;
  const double k = protocol::ProbeValues(*spec, c).at("stiffness_N_m");
  const double P = 0.8e6 * 3.141592653589793 * 3e-4 * 3e-4;
  ExpectRelNear(0.1 * 0.04, P / (k * 6e-4), 1e-12, "the probe's shift over D");
  // Effects without a probe of their own are probed at their defaults.
  const protocol::EffectSpec* s = protocol::FindEffect("bond_softening");
  EXPECT_EQ(protocol::ProbeValues(*s, c).at("softening_ratio"), s->parameters.at(0).default_value);
}

}  // namespace
}  // namespace agglofit::testing
