// Twin experiments: curves made by the engine itself at known bond parameters, fitted back by both
// fitters on a small tablet (1,000 particles, the default 153 MPa protocol, faster piston and
// platens). On the packing that made the data, the fit must land within 2 % of the truth; on other
// packings, within the recovery targets and its own 1-sigma.
#include <cmath>
#include <filesystem>

#include <unistd.h>

#include "agglofit/calibration/fitters.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::protocol;

using namespace agglofit::calibration;

constexpr double kEb = 220.0, kSigmaC = 12.0;  // [MPa], the paper's constant fit (Sec. 4.2.2)

nlohmann::json TwinScenario() {
  return {{"sample", {{"particles", 1000}}},
          {"compaction", {{"piston_speed_m_s", 4e-3}}},
          {"relaxation", {{"kinetic_energy_ratio", 0.05}, {"min_steps", 500}}},
          {"diametral", {{"platen_speed_m_s", 4e-3}, {"max_dLD", 0.06}, {"output_every_dLD", 2e-4}}}};
}

std::string Cache() { return ::testing::TempDir() + "agglofit_fit_tablets_" + std::to_string(getpid()); }

struct CacheCleanup : ::testing::Environment {
  void TearDown() override { std::filesystem::remove_all(Cache()); }
};
const auto* const kCleanup = ::testing::AddGlobalTestEnvironment(new CacheCleanup);

std::vector<Tablet> Tablets(const std::vector<std::uint64_t>& seeds) {
  std::vector<Tablet> t;
  for (std::uint64_t s : seeds) t.push_back(PrepareTablet(TwinScenario(), s, Cache()));
  return t;
}

// The full curve of one tablet at the true parameters, as a lab file would hold it.
Curve TwinCurve(const Tablet& t) {
  nlohmann::json j = t.state.scenario;
  j["diametral"] = TwinScenario()["diametral"];
  ParameterSpace::Default().Apply({kEb, kSigmaC}, j);
  const ProtocolResult r = RunProtocol(ParseScenario(j), ProtocolOptions{}, t.state);
  Curve c{"twin", {}, {}};
  for (const CurveRow& row : r.diametral.curve) {
    c.dLD.push_back(row.dLD);
    c.sigma1.push_back(row.sigma1);
  }
  return c;
}

FitResult FitTwin(const std::string& method, const std::vector<std::uint64_t>& data_seeds,
                  const std::vector<std::uint64_t>& tablet_seeds) {
  std::vector<Curve> curves;
  for (const Tablet& t : Tablets(data_seeds)) curves.push_back(TwinCurve(t));
  CurveObjective objective(TwinScenario(), Tablets(tablet_seeds), Resample(curves, 40), ParameterSpace::Default());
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
  ExpectSamePackingRecovered(FitTwin("nlopt", {1}, {1}));
}

TEST(TwinFit, CeresRecoversTheParametersOfTheSamePackingWithin2Percent) {
  ExpectSamePackingRecovered(FitTwin("ceres", {1}, {1}));
}

// Curves of 16 packings that the fit never sees, fitted on 16 other tablets (the replicate count the
// test can afford: at 1,000 particles one tablet's peak scatters by about 11 %, 1 sd). Both fitters
// must give a 1-sigma honest about the packing scatter: the miss lies within 2 sigma, and the interval
// is narrow enough to say something (sigma below twice the recovery targets of sigma_c 10 % and E_b
// 20 %). Whether the targets themselves are met is a property of the tablet size and count, not of
// the fitters: experiments/twin_recovery.sh measures it (on the Eq. 4 model at this size, sigma_c
// lands about 10 % low, at under 1 sigma; README, "Twin recovery").
TEST(TwinFit, BothFittersRecoverTheParametersOfOtherPackingsWithAnHonestSigma) {
  const std::vector<Tablet> lab = PrepareTablets(TwinScenario(), 17, 16, Cache());
  std::vector<Curve> curves;
  for (const Tablet& t : lab) curves.push_back(TwinCurve(t));
  const CurveSet data = Resample(curves, 60);
  const std::vector<Tablet> tablets = PrepareTablets(TwinScenario(), 1, 16, Cache());
  for (const std::string method : {"ceres", "nlopt"}) {
    CurveObjective objective(TwinScenario(), tablets, data, ParameterSpace::Default());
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
}

// Bonds so stiff that the time-step guard refuses the run: the global stage samples such a point, it is
// recorded as infeasible and the fit carries on to a feasible best point.
TEST(TwinFit, AnInfeasibleEvaluationIsCountedAndTheFitGoesOn) {
  const std::vector<Tablet> t = Tablets({1});
  ParameterSpace space = ParameterSpace::Default();
  space[0].hi = 1e8;  // [MPa]; DIRECT's point at u = 5/6 is 1e6.7 MPa
  CurveObjective objective(TwinScenario(), t, Resample({TwinCurve(t[0])}, 40), space);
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
