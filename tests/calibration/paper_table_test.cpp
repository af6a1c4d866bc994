// The paper-table method on hand-made grids: mode agreement, the inverse region and the paper point in it.
#include <cmath>

#include <filesystem>
#include <fstream>

#include "agglofit/calibration/paper_table.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::calibration;

PaperVariant Variant(double sigma_f, double sd, const std::string& mode, double E_b, double sigma_c) {
  PaperVariant v;
  v.name = "test";
  v.mode = mode;
  v.sigma_f = sigma_f, v.sigma_f_sd = sd;
  v.E_b_lo = v.E_b_hi = E_b;
  v.sigma_c_lo = v.sigma_c_hi = sigma_c;
  return v;
}

// A 4 x 4 geometric grid (factor 2 in both) whose sigma_f is sigma_c / 10 and whose mode is ductile
// below E_b = 100 MPa: the consistent cells of a variant are then known in advance.
std::vector<TablePoint> Grid() {
  std::vector<TablePoint> grid;
  for (double e : {50.0, 100.0, 200.0, 400.0})
    for (double s : {5.0, 10.0, 20.0, 40.0}) grid.push_back({e, s, s / 10.0, e < 100.0 ? "ductile" : "semi-brittle"});
  return grid;
}

TEST(PaperTable, ModeAgreementAdmitsTheMixedLabel) {
  EXPECT_TRUE(ModeAgrees("semi-brittle (some brittle)", "semi-brittle"));
  EXPECT_TRUE(ModeAgrees("semi-brittle (some brittle)", "brittle"));
  EXPECT_TRUE(ModeAgrees("brittle", "brittle"));
  EXPECT_FALSE(ModeAgrees("semi-brittle", "brittle"));
  EXPECT_FALSE(ModeAgrees("ductile", "semi-brittle"));
  EXPECT_TRUE(ModeAgrees("ductile", "ductile"));
}

TEST(PaperTable, InverseKeepsTheCellsWithinOneSdAndOfTheSameMode) {
  // sigma_f 1.0 +- 0.1 selects sigma_c = 10 (sigma_f 1.0); semi-brittle selects E_b >= 100.
  const Inverse inv = InvertOnGrid(Variant(1.0, 0.1, "semi-brittle", 200.0, 10.0), Grid(), std::log(2.0), std::log(2.0));
  ASSERT_EQ(inv.consistent.size(), 3u);
  EXPECT_EQ(inv.E_b_lo, 100.0);
  EXPECT_EQ(inv.E_b_hi, 400.0);
  EXPECT_EQ(inv.sigma_c_lo, 10.0);
  EXPECT_EQ(inv.sigma_c_hi, 10.0);
  EXPECT_TRUE(inv.paper_inside);
}

TEST(PaperTable, PaperPointInsideTheBoxWidenedByHalfAStep) {
  // The box is sigma_c = 10 exactly; half a factor-2 step widens it to 10 / sqrt 2 .. 10 sqrt 2.
  const auto grid = Grid();
  const double step = std::log(2.0);
  EXPECT_TRUE(InvertOnGrid(Variant(1.0, 0.1, "semi-brittle", 200.0, 14.0), grid, step, step).paper_inside);
  EXPECT_FALSE(InvertOnGrid(Variant(1.0, 0.1, "semi-brittle", 200.0, 14.5), grid, step, step).paper_inside);
  EXPECT_TRUE(InvertOnGrid(Variant(1.0, 0.1, "semi-brittle", 70.8, 10.0), grid, step, step).paper_inside);
  EXPECT_FALSE(InvertOnGrid(Variant(1.0, 0.1, "semi-brittle", 70.0, 10.0), grid, step, step).paper_inside);
}

TEST(PaperTable, NoConsistentCellLeavesThePaperPointOutside) {
  const Inverse inv = InvertOnGrid(Variant(9.0, 0.1, "brittle", 200.0, 10.0), Grid(), std::log(2.0), std::log(2.0));
  EXPECT_TRUE(inv.consistent.empty());
  EXPECT_FALSE(inv.paper_inside);
}

TEST(PaperTable, LogStepOfAGeometricGrid) {
  ExpectRelNear(std::log(1.5), LogStep({5, 7.5, 11.25}), 1e-12, "ln step");
  EXPECT_EQ(LogStep({5}), 0.0);
}

TEST(PaperTable, VariantsReadFromThePaperFacts) {
  const auto variants = ReadPaperVariants(ReadJsonFile(std::string(AGGLOFIT_SOURCE_DIR) + "/data/paper_facts.json"));
  ASSERT_EQ(variants.size(), 6u);
  EXPECT_EQ(variants[0].name, "PS");
  EXPECT_EQ(variants[0].E_b(), 250.0);  // the middle of 200-300 MPa
  EXPECT_EQ(variants[0].sigma_c(), 11.0);
  EXPECT_EQ(variants[0].sigma_f, 0.84);
}

// A wrong facts file is named with the JSON path, not by the JSON library or a vector's range check.
TEST(PaperTable, AWrongFactsFileIsNamedWithThePath) {
  auto error = [](const nlohmann::json& facts) {
    try {
      (void)ReadPaperVariants(facts, "facts.json");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error(nlohmann::json::object()).find("facts.json: $.variants_153_MPa: missing"), std::string::npos);
  const nlohmann::json short_sf = nlohmann::json::parse(
      R"({"variants_153_MPa": {"rows": [{"variant": "PS", "mode": "brittle", "sigma_f_MPa": [0.8],
          "E_b_MPa": [200, 300], "sigma_c_MPa": [10, 12]}]}})");
  const std::string e = error(short_sf);
  EXPECT_NE(e.find("facts.json: $.variants_153_MPa.rows[0].sigma_f_MPa: got [0.8]; expected [mean, sd] in MPa"),
            std::string::npos) << e;
}

// The table runs its grid (hours) before the fits: their curves are checked before the tablet is made.
TEST(PaperTable, FitCurvesAreCheckedBeforeTheTabletIsPrepared) {
  const std::string bad = ScratchPath("table_bad.csv");
  std::ofstream(bad) << "dLD,sigma1_MPa\n0.001,0.1\n0.002,0.2\n";
  PaperTableJob job;
  job.cache = ScratchPath("table_cache");
  job.fits["PS"].curves = {bad};
  try {
    (void)RunPaperTable(job);
    ADD_FAILURE() << "no error";
  } catch (const CurveError& e) {
    EXPECT_NE(std::string(e.what()).find("table_bad.csv: 2 data rows"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(job.cache)) << "a tablet was prepared";
}

TEST(PaperTable, ConfigWithoutTheTableColumnsIsRejectedAtLoadTime) {
  nlohmann::json config = nlohmann::json::parse(R"({"fits": {"PS": {"curves": ["a.csv"], "parameters": ["E_b"]}}})");
  config["facts"] = std::string(AGGLOFIT_SOURCE_DIR) + "/data/paper_facts.json";
  try {
    (void)ReadPaperTableJob(config, "table.json");
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("table.json: fits.PS.parameters must include E_b and sigma_c"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace agglofit::testing
