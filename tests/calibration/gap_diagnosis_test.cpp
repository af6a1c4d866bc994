// The gap diagnosis's inputs (calibration/gap/diagnosis.h, harness.h): the conditions file and its
// errors, unknown effects, the harness's case folders, and the probe that makes an effect visible.
#include <cmath>
#include <filesystem>
#include <fstream>


#include "agglofit/calibration/gap/diagnosis.h"
#include "agglofit/calibration/gap/harness.h"
#include "agglofit/protocol/effects/effect.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

namespace fs = std::filesystem;
using namespace agglofit::calibration::gap;

std::string FreshScratchDir(const std::string& name) {
  const std::string d = ScratchPath("gap_" + name);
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

// The verdict's rule (diagnosis.h): out of the noise, shrinking the held-out gap, and removing at
// least min_shrink of the fitted misfit; a refit that stands out of the noise but removes little is
// named as such, not as the cause.
TEST(GapVerdictRule, AnEffectMustStandOutOfTheNoiseShrinkTheHeldOutGapAndRemoveEnoughOfTheMisfit) {
  GapJob job;  // verdict_z 3, min_shrink 0.25
  const RefitOutcome screened_out{false, 0.0, 0.0, 0.0, true};
  const RefitOutcome small{true, 10.0, 5.0, 0.04, true};       // far out of the noise, 4 % of the gap
  const RefitOutcome noisy{true, 2.0, 50.0, 0.60, true};       // a large drop within the noise
  const RefitOutcome overfit{true, 8.0, 40.0, 0.50, false};    // the held-out gap grows
  const RefitOutcome cause{true, 6.0, 20.0, 0.70, true};
  const RefitOutcome weaker_cause{true, 9.0, 10.0, 0.30, true};
  VerdictChoice c = ChooseVerdict({screened_out, small, noisy, overfit}, job);
  EXPECT_EQ(c.best, -1);
  EXPECT_EQ(c.small, 1);
  c = ChooseVerdict({small, weaker_cause, cause, noisy}, job);
  EXPECT_EQ(c.best, 2) << "the largest excess drop among those that qualify, not the largest z";
  EXPECT_EQ(c.small, 0);
  job.min_shrink = 0.0;
  EXPECT_EQ(ChooseVerdict({small}, job).best, 0);
}

// A probe at which the runs fail is weakened halfway towards the effect's off value, on the
// diagnosed parameters that declare one; the base parameters and the others stay.
TEST(GapProbe, AFailedProbeIsWeakenedHalfwayTowardsOff) {
  const protocol::EffectSpec* p = protocol::FindEffect("pressure_dependent_strength");
  ASSERT_NE(p, nullptr);
  const std::vector<double> probe{220e6, 12e6, 1.0};  // E_b, sigma_c, then the diagnosed exponent
  const std::vector<double> once = WeakerProbe(*p, probe, 2);
  EXPECT_EQ(once, (std::vector<double>{220e6, 12e6, 0.5}));
  EXPECT_EQ(WeakerProbe(*p, once, 2), (std::vector<double>{220e6, 12e6, 0.25}));
  const protocol::EffectSpec* seating = protocol::FindEffect("seating");
  ASSERT_NE(seating, nullptr);
  EXPECT_TRUE(WeakerProbe(*seating, {220e6, 12e6, 0.005, 5e4}, 2).empty()) << "seating declares no off value";
  EXPECT_FALSE(Error([&] { WeakerProbe(*p, {220e6, 12e6}, 2); }).empty()) << "a probe without the effect's values";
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

// gap-check's made cases take the conditions without curves (it makes them); a curve listed there is
// an error, and the settings come back as given.
TEST(GapConditions, TheHarnessSettingsTakeNamesAndSettingsAndRefuseCurves) {
  const std::string d = FreshScratchDir("condition_settings");
  Write(d + "/c.json", R"({"conditions": [{"name": "76MPa", "set": {"compaction.sigma_z_Pa": 76e6}}, {"name": "153MPa"}],
                           "held_out": "76MPa"})");
  const ConditionsFile f = ReadConditionSettings(d + "/c.json");
  ASSERT_EQ(f.conditions.size(), 2u);
  EXPECT_EQ(f.conditions[0].set["compaction.sigma_z_Pa"], 76e6);
  EXPECT_TRUE(f.conditions[1].curves.empty());
  EXPECT_EQ(f.held_out, "76MPa");
  Write(d + "/c.json", R"({"conditions": [{"name": "76MPa", "curves": ["a.csv"]}]})");
  const std::string e = Error([&] { ReadConditionSettings(d + "/c.json"); });
  EXPECT_NE(e.find(d + "/c.json: /conditions/0/curves: gap-check makes each condition's curves itself"), std::string::npos) << e;
  EXPECT_NE(ConditionScenario(nlohmann::json::object(), f.conditions[0])["compaction"]["sigma_z_Pa"], nullptr);
  EXPECT_EQ(ConditionScenario(nlohmann::json::object(), f.conditions[0])["compaction"]["sigma_z_Pa"], 76e6);
}

// A closed form of the harness's visibility: packings that scatter by -s, 0, +s about one line (sample
// sd s, above the 2 % floor), shifted by a constant delta with the effect, so the shift is delta / s
// per condition; two conditions at delta = s/2 and s give an RMS of sqrt((1/4 + 1) / 2), and three
// fitted replicates a noise of sqrt(2/3).
TEST(GapHarness, TheVisibilityIsTheEffectsMeanShiftOverTheReplicateSdAgainstTheNoiseOfTwoMeans) {
  const double s = 0.1e6;
  auto line = [](double offset) {
    calibration::Curve c;
    for (int k = 0; k <= 30; ++k) {
      c.dLD.push_back(0.05 * k / 30.0);
      c.sigma1.push_back(1e6 * k / 30.0 + offset);
    }
    return c;
  };
  std::vector<std::vector<calibration::Curve>> with(2), without(2);
  for (std::size_t c = 0; c < 2; ++c)
    for (double a : {-s, 0.0, s}) {
      without[c].push_back(line(a));
      with[c].push_back(line(a + (c == 0 ? 0.5 : 1.0) * s));
    }
  const Visibility v = EffectVisibility(with, without, 3, 40);
  EXPECT_NEAR(v.shift, std::sqrt((0.25 + 1.0) / 2.0), 1e-9);
  EXPECT_NEAR(v.noise, std::sqrt(2.0 / 3.0), 1e-12);
  EXPECT_NEAR(v.ratio, v.shift / v.noise, 1e-12);
  EXPECT_FALSE(Error([&] { EffectVisibility(with, {without[0]}, 3, 40); }).empty()) << "unpaired conditions";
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
  Write(d + "/cases/bad/truth.json", R"({"effect": "seating", "visibility": 3})");
  EXPECT_NE(Error([&] { ScoreCases(job, d + "/cases", {}); }).find(d + "/cases/bad/truth.json: $.visibility"), std::string::npos);
  Write(d + "/cases/bad/truth.json", R"({"effect": "seating", "base": {"E_b_MPa": 220}})");
  EXPECT_NE(Error([&] { ScoreCases(job, d + "/cases", {}); }).find(d + "/cases/bad/truth.json: $.base"), std::string::npos);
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
