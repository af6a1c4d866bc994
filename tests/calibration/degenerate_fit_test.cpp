// Fits on degenerate data and damaged logs, on a small tablet (fixture loose_tablets): a curve whose
// stress is zero everywhere (every weight 0, every residual infinite) is infeasible at every point
// and both fitters stop with a message instead of handing a NaN Jacobian to a decomposition; a slope
// that cannot be evaluated leaves the 1-sigma unavailable with its reason, not zero; a log line
// holding a non-finite cost is skipped, naming the log and the line.
#include <cmath>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "agglofit/calibration/fitters.h"
#include "fixtures/shared_tablets.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::protocol;
using namespace agglofit::calibration;

Tablet LooseTablet() { return PrepareTablet(shared::LooseScenario(), 3, shared::LooseCache()); }

// One replicate of 20 grid points over dL/D in [0.001, 0.02] with the given stress, built directly
// (not through the curve reader, which may refuse such data before it gets here).
CurveSet FlatData(double sigma) {
  CurveSet d;
  Curve c{"flat", {}, {}};
  for (int k = 1; k <= 20; ++k) {
    c.dLD.push_back(0.001 * k);
    c.sigma1.push_back(sigma);
  }
  d.grid = c.dLD;
  d.mean = c.sigma1;
  d.sd.assign(d.grid.size(), 0.0);
  d.on_grid = {c.sigma1};
  d.replicates = {c};
  return d;
}

// sigma = 0 everywhere: the weight floor (2 % of the peak) is 0, so (sim - 0) / 0 is infinite. Such
// an evaluation used to be "ok" with an infinite cost.
TEST(DegenerateData, AZeroStressCurveMakesEveryEvaluationInfeasibleNamingTheZeroWeight) {
  CurveObjective o(shared::LooseScenario(), {LooseTablet()}, FlatData(0.0), ParameterSpace::Default());
  const Evaluation& e = o.Evaluate({220.0, 12.0});
  EXPECT_FALSE(e.ok) << "cost " << e.cost;
  EXPECT_NE(std::string::npos, e.failure.find("non-finite residual")) << e.failure;
  EXPECT_NE(std::string::npos, e.failure.find("weight 0 Pa")) << e.failure;
  EXPECT_NE(std::string::npos, e.failure.find("peak stress is 0 Pa")) << e.failure;
}

// Ceres used to die with SIGSEGV in its covariance SVD on the NaN Jacobian of such a point; NLopt
// reported the first point with sigma 0. Both now stop with the reason.
TEST(DegenerateData, BothFittersStopWithTheReasonOnAZeroStressCurve) {
  const Tablet t = LooseTablet();
  for (const std::string method : {"ceres", "nlopt"}) {
    CurveObjective o(shared::LooseScenario(), {t}, FlatData(0.0), ParameterSpace::Default());
    FitOptions opt;
    opt.method = method;
    opt.max_evaluations = 2;
    opt.global_evaluations = 0;
    std::string error = "no error";
    try {
      Fit(o, opt);
    } catch (const std::runtime_error& e) {
      error = e.what();
    }
    EXPECT_NE(std::string::npos, error.find("every evaluation was infeasible")) << method << ": " << error;
    EXPECT_NE(std::string::npos, error.find("non-finite residual")) << method << ": " << error;
  }
}

// Slopes taken 0.8 of the box away (on an E_b range up to 1e9 MPa): bonds the time-step guard
// refuses, or so weak that the seating breaks the tablet. The fit keeps its best point but has no
// Jacobian, so no 1-sigma: NaN (null in fit.json) with the reason, where it used to print "+- 0".
TEST(DegenerateData, TheSigmaIsUnavailableWithItsReasonWhenTheSlopeCannotBeEvaluated) {
  const Tablet t = LooseTablet();
  ParameterSpace space = ParameterSpace::Default();
  space[0].hi = 1e9;  // [MPa]
  CurveObjective o(shared::LooseScenario(), {t}, shared::TwinData(t, shared::LooseScenario()["diametral"], 20), space);
  FitOptions opt;
  opt.method = "nlopt";
  opt.max_evaluations = 1;  // the start only
  opt.global_evaluations = 0;
  opt.start = {220.0, 12.0};
  opt.step = 0.8;
  const FitResult r = Fit(o, opt);
  ASSERT_EQ(2u, r.sigma.size());
  EXPECT_TRUE(std::isnan(r.sigma[0]) && std::isnan(r.sigma[1])) << r.sigma[0] << ", " << r.sigma[1];
  EXPECT_NE(std::string::npos, r.sigma_unavailable.find("infeasible")) << r.sigma_unavailable;
  const nlohmann::json j = r.ToJson(o.space());
  EXPECT_TRUE(j.at("parameters").at(0).at("sigma").is_null()) << j.dump();
  EXPECT_EQ(r.sigma_unavailable, j.at("sigma_unavailable"));
  EXPECT_TRUE(j.at("covariance").empty());
}

// A log written by a build that kept non-finite costs holds "cost": null on an "ok" line. Resuming
// used to stop with nlohmann's anonymous type error; the line is now skipped (the point evaluated
// again), naming the log and the line.
TEST(DegenerateData, ALogLineWithANullCostIsSkippedNamingTheLogAndTheLine) {
  const Tablet t = LooseTablet();
  const CurveSet data = FlatData(1e6);
  ObjectiveOptions opt;
  opt.log_path = ScratchPath("degenerate_log") + ".jsonl";
  std::filesystem::remove(opt.log_path);
  {
    CurveObjective o(shared::LooseScenario(), {t}, data, ParameterSpace::Default(), opt);
    ASSERT_TRUE(o.Evaluate({220.0, 12.0}).ok);
  }
  nlohmann::json line;
  {
    std::ifstream in(opt.log_path);
    in >> line;
  }
  ASSERT_TRUE(line.at("ok").get<bool>());
  line["cost"] = nullptr;
  line["residuals"][3] = nullptr;
  {
    std::ofstream out(opt.log_path, std::ios::trunc);
    out << "\n" << line.dump() << "\n";  // on line 2
  }
  std::vector<std::string> skipped;
  opt.on_log_line_skipped = [&](const std::string& why) { skipped.push_back(why); };
  CurveObjective resumed(shared::LooseScenario(), {t}, data, ParameterSpace::Default(), opt);
  std::filesystem::remove(opt.log_path);
  EXPECT_EQ(0u, resumed.evaluations()) << "the damaged line must not be reloaded";
  ASSERT_EQ(1u, skipped.size());
  EXPECT_EQ(0u, skipped[0].find(opt.log_path + ":2: skipped")) << skipped[0];
  EXPECT_NE(std::string::npos, skipped[0].find("null")) << skipped[0];
}

}  // namespace
}  // namespace agglofit::testing
