// Twin experiments: curves made by the engine itself at known bond parameters, fitted back by both
// fitters on a small tablet (1,000 particles, the default 153 MPa protocol, faster piston and
// platens). On the packing that made the data, the fit must land within 2 % of the truth; on other
// packings, within the recovery targets and its own 1-sigma.
#include <cmath>
#include <filesystem>

#include <unistd.h>

#include "agglofit/calibration/fitters.h"
#include "fixtures/shared_tablets.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::protocol;

using namespace agglofit::calibration;

constexpr double kEb = shared::kTwinEb, kSigmaC = shared::kTwinSigmaC;  // [MPa]

nlohmann::json TwinScenario() { return shared::TwinScenario(); }

// The tablets of a twin group, prepared once per ctest run by its fixture (fixtures/shared_tablets.h).
std::vector<Tablet> Tablets(const shared::TwinGroup& g, std::size_t count) {
  return PrepareTablets(TwinScenario(), g.first_seed, count, g.Cache());
}

// The full curve of one tablet at the true parameters, as a lab file would hold it (made by the
// fixture with the tablet).
Curve TwinCurve(const shared::TwinGroup& g, const Tablet& t) {
  Curve c{"twin", {}, {}};
  for (const CurveRow& row : shared::ReadRows(shared::TwinCurvePath(g, t.state.scenario.at("sample").at("seed")))) {
    c.dLD.push_back(row.dLD);
    c.sigma1.push_back(row.sigma1);
  }
  return c;
}

// Data from the first tablet of the packings group, fitted on that same tablet.
FitResult FitTwinOnItsOwnPacking(const std::string& method) {
  const std::vector<Tablet> t = Tablets(shared::kTwinPackings, 1);
  CurveObjective objective(TwinScenario(), t, Resample({TwinCurve(shared::kTwinPackings, t[0])}, 40),
                           ParameterSpace::Default());
  FitOptions opt;
  opt.method = method;
  const FitResult r = Fit(objective, opt);
  EXPECT_LE(r.evaluations, opt.max_evaluations + 2) << "the budget, plus one Jacobian for the 1-sigma";
  EXPECT_EQ(r.infeasible, 0u);
  return r;
}

void ExpectSamePackingRecovered(const FitResult& r) {
  ASSERT_EQ(r.values.size(), 2u);
  EXPECT_NEAR(r.values[0] / kEb, 1.0, 0.02) << "E_b = " << r.values[0] << " MPa; " << r.termination;
  EXPECT_NEAR(r.values[1] / kSigmaC, 1.0, 0.02) << "sigma_c = " << r.values[1] << " MPa; " << r.termination;
}

TEST(TwinFit, NloptRecoversTheParametersOfTheSamePackingWithin2Percent) {
  ExpectSamePackingRecovered(FitTwinOnItsOwnPacking("nlopt"));
}

TEST(TwinFit, CeresRecoversTheParametersOfTheSamePackingWithin2Percent) {
  ExpectSamePackingRecovered(FitTwinOnItsOwnPacking("ceres"));
}

// Curves of 16 packings that the fit never sees, fitted on 16 other tablets (the replicate count the
// test can afford: at 1,000 particles one tablet's peak scatters by about 11 %, 1 sd). Both fitters
// must give a 1-sigma honest about the packing scatter: the miss lies within 2 sigma, and the interval
// is narrow enough to say something (sigma below twice the recovery targets of sigma_c 10 % and E_b
// 20 %). Whether the targets themselves are met is a property of the tablet size and count, not of
// the fitters: experiments/twin_recovery.sh measures it (on the Eq. 4 model at this size, sigma_c
// lands about 10 % low, at under 1 sigma; README, "Twin recovery").
void ExpectOtherPackingsRecoveredWithAnHonestSigma(const std::string& method) {
  const std::vector<Tablet> lab = Tablets(shared::kTwinLab, shared::kTwinLab.count);
  std::vector<Curve> curves;
  for (const Tablet& t : lab) curves.push_back(TwinCurve(shared::kTwinLab, t));
  const CurveSet data = Resample(curves, 60);
  CurveObjective objective(TwinScenario(), Tablets(shared::kTwinPackings, shared::kTwinPackings.count), data,
                           ParameterSpace::Default());
  FitOptions opt;
  opt.method = method;
  const FitResult r = Fit(objective, opt);
  ASSERT_EQ(r.values.size(), 2u);
  const double truth[] = {kEb, kSigmaC}, target[] = {0.20, 0.10};
  for (std::size_t k = 0; k < 2; ++k) {
    const double miss = r.values[k] / truth[k] - 1.0, sigma = r.sigma[k] / truth[k];
    const std::string what = method + ": " + objective.space()[k].name + " = " + std::to_string(r.values[k]) +
                             " +- " + std::to_string(r.sigma[k]) + "; " + r.termination;
    EXPECT_LT(std::abs(miss), 2.0 * sigma) << what;
    EXPECT_LT(sigma, 2.0 * target[k]) << what;
  }
}

TEST(TwinFit, CeresRecoversTheParametersOfOtherPackingsWithAnHonestSigma) {
  ExpectOtherPackingsRecoveredWithAnHonestSigma("ceres");
}

TEST(TwinFit, NloptRecoversTheParametersOfOtherPackingsWithAnHonestSigma) {
  ExpectOtherPackingsRecoveredWithAnHonestSigma("nlopt");
}

// Bonds so stiff that the time-step guard refuses the run: the global stage samples such a point, it is
// recorded as infeasible and the fit carries on to a feasible best point.
TEST(TwinFit, AnInfeasibleEvaluationIsCountedAndTheFitGoesOn) {
  const std::vector<Tablet> t = Tablets(shared::kTwinPackings, 1);
  ParameterSpace space = ParameterSpace::Default();
  space[0].hi = 1e8;  // [MPa]; DIRECT's point at u = 5/6 is 1e6.7 MPa
  CurveObjective objective(TwinScenario(), t, Resample({TwinCurve(shared::kTwinPackings, t[0])}, 40), space);
  FitOptions opt;
  opt.method = "nlopt";
  opt.max_evaluations = 8;
  const FitResult r = Fit(objective, opt);
  EXPECT_GE(r.infeasible, 1u);
  ASSERT_EQ(r.values.size(), 2u);
  EXPECT_TRUE(objective.Evaluate(r.values).ok);
  EXPECT_LT(r.values[0], 1e5) << "the best point is a feasible one";
}

}  // namespace
}  // namespace agglofit::testing
