// The breakage rule as a file, and its brittleness thresholds centred between exemplars: checked
// against means, pooled sds and margins worked out by hand.
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "agglofit/calibration/breakage_rule.h"
#include "agglofit/calibration/paper_table.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::calibration;

BreakageFeatures Shape(double drop, std::optional<double> fall, double roundness, std::optional<double> energy_jump) {
  BreakageFeatures f;
  f.steepest_drop = drop;
  f.fall_rate = fall;
  f.peak_roundness = roundness;
  f.kinetic_energy_jump = energy_jump;
  f.plateau_length = 0.005;  // a failed tablet; the failure terms are not what is trained
  return f;
}

// Two exemplars a class, each feature +-d about its class mean: every pooled sd is d sqrt(2).
const std::vector<BreakageFeatures> kBrittle{Shape(0.40, 0.45, 2.0, 1.0), Shape(0.50, 0.55, 2.4, 1.4)};
const std::vector<BreakageFeatures> kSemi{Shape(0.20, 0.25, 3.0, 0.2), Shape(0.30, 0.35, 3.4, 0.6)};

TEST(BreakageRule, CentringPutsEachThresholdAtTheMidpointOfTheClassMeansWithThePooledSdAsItsScale) {
  const CentredRule c = CentreBrittleness(kBrittle, kSemi);
  const double sd_01 = 0.1 / std::sqrt(2.0), sd_04 = 0.4 / std::sqrt(2.0);  // sqrt of the mean of two variances
  EXPECT_NEAR(c.rule.brittle_drop, 0.35, 1e-12);
  EXPECT_NEAR(c.rule.brittle_drop_scale, sd_01, 1e-12);
  EXPECT_NEAR(c.rule.brittle_fall_rate, 0.40, 1e-12);
  EXPECT_NEAR(c.rule.brittle_fall_rate_scale, sd_01, 1e-12);
  EXPECT_NEAR(c.rule.brittle_roundness, 2.7, 1e-12);
  EXPECT_NEAR(c.rule.brittle_roundness_scale, sd_04, 1e-12);
  EXPECT_NEAR(c.rule.brittle_energy_jump, 0.8, 1e-12);
  EXPECT_NEAR(c.rule.brittle_energy_jump_scale, sd_04, 1e-12);
  ASSERT_EQ(c.features.size(), 4u);
  EXPECT_EQ(c.features[0].name, "steepest_drop");
  EXPECT_NEAR(c.features[0].d_prime, 0.2 / sd_01, 1e-9);
  EXPECT_NEAR(c.features[2].d_prime, -1.0 / sd_04, 1e-9);  // roundness 2.2 against 3.2: lower on brittle curves
  for (const FeatureSeparation& f : c.features) EXPECT_TRUE(f.in_rule_direction) << f.name;
  // The failure (ductile) terms are not touched.
  const BreakageRule shipped;
  EXPECT_EQ(c.rule.failure_drop, shipped.failure_drop);
  EXPECT_EQ(c.rule.plateau_length, shipped.plateau_length);
}

TEST(BreakageRule, ACurveAtTheMidpointsIsEvenAndOneAtTheBrittleMeansGetsTheMarginWorkedOutByHand) {
  const BreakageRule r = CentreBrittleness(kBrittle, kSemi).rule;
  EXPECT_NEAR(ClassifyBreakage(Shape(0.35, 0.40, 2.7, 0.8), r).brittleness_margin, 0.0, 1e-12);
  // Brittle means 0.45, 0.50, 2.2, 1.2: terms sqrt(2), sqrt(2), 0.5 / (0.4 / sqrt 2), 0.4 / (0.4 / sqrt 2).
  const double expected = (3.0 * std::sqrt(2.0) + 1.25 * std::sqrt(2.0)) / 4.0;
  EXPECT_NEAR(ClassifyBreakage(Shape(0.45, 0.50, 2.2, 1.2), r).brittleness_margin, expected, 1e-9);
  // Each exemplar is on its class's side.
  for (const BreakageFeatures& f : kSemi) EXPECT_LT(ClassifyBreakage(f, r).brittleness_margin, 0.0);
  for (const BreakageFeatures& f : kBrittle) EXPECT_GT(ClassifyBreakage(f, r).brittleness_margin, 0.0);
}

TEST(BreakageRule, AFeatureMissingOnACurveIsCentredOnTheCurvesThatHaveIt) {
  std::vector<BreakageFeatures> brittle = kBrittle;
  brittle.push_back(Shape(0.45, std::nullopt, 2.2, std::nullopt));  // adds nothing to fall or energy
  const CentredRule c = CentreBrittleness(brittle, kSemi);
  EXPECT_EQ(c.features[1].brittle_curves, 2u);
  EXPECT_EQ(c.features[0].brittle_curves, 3u);
  EXPECT_NEAR(c.rule.brittle_fall_rate, 0.40, 1e-12);
  // One curve of a class is not enough for a spread.
  std::vector<BreakageFeatures> one_fall{Shape(0.4, 0.45, 2.0, 1.0), Shape(0.5, std::nullopt, 2.4, 1.4)};
  EXPECT_THROW((void)CentreBrittleness(one_fall, kSemi), std::invalid_argument);
  // No spread at all: no scale.
  const std::vector<BreakageFeatures> same{Shape(0.4, 0.45, 2.0, 1.0), Shape(0.4, 0.45, 2.0, 1.0)};
  EXPECT_THROW((void)CentreBrittleness(same, same), std::invalid_argument);
}

TEST(BreakageRule, ExemplarsThatDifferAgainstTheRulesDirectionAreFlagged) {
  // Semi-brittle curves with the sharper peaks: roundness then points the wrong way.
  std::vector<BreakageFeatures> semi = kSemi;
  for (BreakageFeatures& f : semi) f.peak_roundness -= 1.5;  // 1.5, 1.9 against the brittle 2.0, 2.4
  const CentredRule c = CentreBrittleness(kBrittle, semi);
  EXPECT_TRUE(c.features[0].in_rule_direction);
  EXPECT_FALSE(c.features[2].in_rule_direction);
}

TEST(BreakageRule, AFileRoundTripsEveryFieldAndARuleFileIsCheckedKeyByKey) {
  BreakageRule r = CentreBrittleness(kBrittle, kSemi).rule;
  r.gain = 3.5;
  r.conclusive_record = 0.07;
  nlohmann::json j = BreakageRuleToJson(r);
  j["training"] = {{"brittle", {"a.csv"}}};  // provenance, ignored
  EXPECT_EQ(BreakageRuleToJson(BreakageRuleFromJson(j, "rule.json")), BreakageRuleToJson(r));
  // A subset keeps the rest at the shipped values.
  const BreakageRule partial = BreakageRuleFromJson({{"brittle_drop", 0.4}}, "rule.json");
  EXPECT_EQ(partial.brittle_drop, 0.4);
  EXPECT_EQ(partial.brittle_roundness, BreakageRule{}.brittle_roundness);
  auto message = [](const nlohmann::json& bad) {
    try {
      (void)BreakageRuleFromJson(bad, "rule.json");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({{"brittle_dorp", 0.3}}).find("rule.json: $.brittle_dorp: not a field"), std::string::npos);
  EXPECT_NE(message({{"brittle_drop_scale", 0.0}}).find("rule.json: $.brittle_drop_scale: got 0.0; expected a positive"),
            std::string::npos);
  EXPECT_NE(message({{"brittle_drop", "0.3"}}).find("expected a finite number"), std::string::npos);
  EXPECT_NE(message(nlohmann::json::array()).find("rule.json: a breakage rule is a JSON object"), std::string::npos);
}

TEST(BreakageRule, TheTableTakesItsPackingsAndItsRuleFromItsConfig) {
  nlohmann::json config = {{"facts", std::string(AGGLOFIT_SOURCE_DIR) + "/data/paper_facts.json"},
                           {"tablet_seeds", {4, 5, 6}},
                           {"rule", {{"brittle_roundness", 2.5}}}};
  const PaperTableJob job = ReadPaperTableJob(config, "table.json");
  EXPECT_EQ(job.tablet_seeds, (std::vector<std::uint64_t>{4, 5, 6}));
  EXPECT_EQ(job.rule.brittle_roundness, 2.5);
  config["tablet_seed"] = 2;
  EXPECT_THROW((void)ReadPaperTableJob(config, "table.json"), std::invalid_argument);
  config.erase("tablet_seeds");
  EXPECT_EQ(ReadPaperTableJob(config, "table.json").tablet_seeds, (std::vector<std::uint64_t>{2}));
  config.erase("tablet_seed");
  config["tablet_seeds"] = {1, -2};
  try {
    (void)ReadPaperTableJob(config, "table.json");
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("table.json: $.tablet_seeds: got [1,-2]"), std::string::npos) << e.what();
  }
  // A rule file that cannot be read is named with the config that named it.
  config["tablet_seeds"] = {1};
  config["rule"] = "no_such_rule.json";
  try {
    (void)ReadPaperTableJob(config, "table.json");
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("table.json: $.rule: no_such_rule.json"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace agglofit::testing
