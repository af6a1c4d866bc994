// The paper's mode map: thresholds read from data/paper_facts.json, regions on either side of each.
#include "agglofit/calibration/mode_map.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::calibration;

nlohmann::json Facts() { return ReadJsonFile(std::string(AGGLOFIT_SOURCE_DIR) + "/data/paper_facts.json"); }

TEST(ModeMap, ThresholdsComeFromThePaperFacts) {
  const ModeMap m = ReadModeMap(Facts(), "paper_facts.json");
  EXPECT_EQ(m.semi_brittle_below, 0.1);  // Sec. 4.1.4, Fig. 7b
  EXPECT_EQ(m.ductile_above, 0.15);
  EXPECT_EQ(m.brittle_below, 0.01);      // Sec. 4.1.6: E_b >= E with sigma_c < 0.01 E_b
  EXPECT_EQ(m.brittle_E_b_over_E_at_least, 1.0);
  EXPECT_EQ(m.particle_E_MPa, 2500.0);   // Table 1
}

TEST(ModeMap, RegionsOnEitherSideOfEachThreshold) {
  const ModeMap m = ReadModeMap(Facts(), "paper_facts.json");
  EXPECT_EQ(MapRegion(m, 0.099, 0.1), "semi-brittle (sigma_c/E_b < 0.1)");
  EXPECT_EQ(MapRegion(m, 0.1, 0.1), "transition (0.1 <= sigma_c/E_b <= 0.15)");
  EXPECT_EQ(MapRegion(m, 0.15, 0.1), "transition (0.1 <= sigma_c/E_b <= 0.15)");
  EXPECT_EQ(MapRegion(m, 0.151, 0.1), "ductile (sigma_c/E_b > 0.15)");
  EXPECT_EQ(MapRegion(m, 0.009, 1.0), "brittle (E_b >= E, sigma_c < 0.01 E_b)");
  EXPECT_EQ(MapRegion(m, 0.01, 1.0), "semi-brittle (sigma_c/E_b < 0.1)");
  EXPECT_EQ(MapRegion(m, 0.009, 0.99), "semi-brittle (sigma_c/E_b < 0.1)");
}

TEST(ModeMap, ThresholdsFollowTheFactsFile) {
  nlohmann::json facts = Facts();
  facts["mode_map_153_MPa"]["ductile_above_sigma_c_over_E_b"] = 0.2;
  EXPECT_EQ(MapRegion(ReadModeMap(facts, "f.json"), 0.18, 0.1), "transition (0.1 <= sigma_c/E_b <= 0.2)");
}

TEST(ModeMap, MissingThresholdNamesTheFileAndPath) {
  nlohmann::json facts = Facts();
  facts["mode_map_153_MPa"].erase("brittle_below_sigma_c_over_E_b");
  try {
    (void)ReadModeMap(facts, "f.json");
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("f.json: $.mode_map_153_MPa.brittle_below_sigma_c_over_E_b: missing"),
              std::string::npos)
        << e.what();
  }
}

TEST(ModeMap, FitUncertaintyPropagatesToTheRatio) {
  // sigma_c / E_b = 10 / 200 with 10 % and 5 % relative sd, uncorrelated: 11.18 % on the ratio;
  // a covariance of +0.5 x 20 x 0.5 MPa^2 (correlation 0.5) removes 2 x 0.5 x 0.1 x 0.05 of its square.
  const ModeMap m = ReadModeMap(Facts(), "paper_facts.json");
  FitRun run;
  run.space = ParameterSpace::Make({"E_b", "sigma_c"});
  run.result.values = {200.0, 10.0};
  run.result.sigma = {20.0, 0.5};
  MapPoint p = FitOnMap(m, run, "x", "semi-brittle");
  ExpectRelNear(0.05, p.sigma_c_over_E_b, 1e-12, "ratio");
  ExpectRelNear(0.05 * std::sqrt(0.01 + 0.0025), p.sigma_c_over_E_b_sd, 1e-12, "ratio sd, uncorrelated");
  ExpectRelNear(200.0 / 2500.0, p.E_b_over_E, 1e-12, "E_b/E");
  ExpectRelNear(20.0 / 2500.0, p.E_b_over_E_sd, 1e-12, "E_b/E sd");
  run.result.covariance = {{400.0, 5.0}, {5.0, 0.25}};
  p = FitOnMap(m, run, "x", "semi-brittle");
  ExpectRelNear(0.05 * std::sqrt(0.01 + 0.0025 - 2 * 0.5 * 0.1 * 0.05), p.sigma_c_over_E_b_sd, 1e-12, "ratio sd, correlated");
}

}  // namespace
}  // namespace agglofit::testing
