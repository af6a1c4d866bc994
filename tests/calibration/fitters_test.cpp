// The Ceres fitter on an objective known in closed form (no DEM): residuals linear in the fitter's
// coordinates, so the least-squares minimum follows from the normal equations.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "agglofit/calibration/fitters.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::calibration;

// r_i = a_i ln(E_b / 220 MPa) + b_i ln(sigma_c / 12 MPa) + c_i: linear in u (E_b and sigma_c are log
// parameters), with its least-squares minimum where the fitted logs solve the 2x2 normal equations.
// With all b_i = 0, sigma_c changes nothing, as on the plateau of unbroken bonds.
class LinearObjective final : public Objective {
 public:
  explicit LinearObjective(std::vector<double> b = kB) : space_(ParameterSpace::Default()), b_(std::move(b)) {}
  const Evaluation& Evaluate(const std::vector<double>& values) override {
    auto it = cache_.find(values);
    if (it != cache_.end()) return it->second;
    Evaluation e;
    e.values = values;
    e.ok = true;
    const double x = std::log(values[0] / 220.0), y = std::log(values[1] / 12.0);
    for (std::size_t i = 0; i < kA.size(); ++i) {
      e.residuals.push_back(kA[i] * x + b_[i] * y + kC[i]);
      e.cost += e.residuals.back() * e.residuals.back();
    }
    return cache_.emplace(values, e).first->second;
  }
  bool Cached(const std::vector<double>& values) const override { return cache_.count(values) > 0; }
  bool Asked(const std::vector<double>& values) const override { return Cached(values); }
  std::size_t asked() const override { return cache_.size(); }
  std::size_t residual_count() const override { return kA.size(); }
  std::size_t simulations() const override { return cache_.size(); }
  std::size_t evaluations() const override { return cache_.size(); }
  const ParameterSpace& space() const override { return space_; }
  std::optional<Eigen::MatrixXd> PackingScatter(const Evaluation&) const override { return std::nullopt; }
  std::vector<bool> AfterPeak() const override { return std::vector<bool>(kA.size(), false); }

  static inline const std::vector<double> kA{1.0, 2.0, -1.0, 0.5}, kB{0.5, -1.0, 1.0, 2.0}, kC{0.1, -0.2, 0.05, 0.3};

 private:
  ParameterSpace space_;
  std::vector<double> b_;
  std::map<std::vector<double>, Evaluation> cache_;
};

// The least-squares minimum of LinearObjective in (ln E_b/220, ln sigma_c/12), by the normal equations.
std::pair<double, double> LinearMinimum() {
  double aa = 0, ab = 0, bb = 0, ac = 0, bc = 0;
  const auto& a = LinearObjective::kA;
  const auto& b = LinearObjective::kB;
  const auto& c = LinearObjective::kC;
  for (std::size_t i = 0; i < a.size(); ++i) {
    aa += a[i] * a[i];
    ab += a[i] * b[i];
    bb += b[i] * b[i];
    ac += a[i] * c[i];
    bc += b[i] * c[i];
  }
  const double det = aa * bb - ab * ab;
  return {(-ac * bb + bc * ab) / det, (-bc * aa + ac * ab) / det};
}

TEST(CeresFit, ReachesTheClosedFormMinimumOfALinearProblem) {
  LinearObjective o;
  FitOptions opt;
  opt.method = "ceres";
  opt.max_evaluations = 30;
  const FitResult r = Fit(o, opt);
  const auto [x, y] = LinearMinimum();
  // The fit stops once its step in u is below the tolerance: in ln(value) that is the tolerance
  // times the log range of each parameter (10-3000 MPa, 1-100 MPa).
  EXPECT_NEAR(x, std::log(r.values[0] / 220.0), opt.tolerance * std::log(3000.0 / 10.0)) << r.termination;
  EXPECT_NEAR(y, std::log(r.values[1] / 12.0), opt.tolerance * std::log(100.0 / 1.0)) << r.termination;
}

TEST(CeresFit, ABudgetEndingInsideAJacobianStopsWithItsReasonAndNothingOnStderr) {
  LinearObjective o;
  FitOptions opt;
  opt.method = "ceres";
  // The start and its two slope points, one step, then the slope at the step's point: the fourth
  // point is the last, so that Jacobian finds no evaluation left and Ceres' evaluation fails.
  opt.max_evaluations = 4;
  ::testing::internal::CaptureStderr();
  const FitResult r = Fit(o, opt);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ("", err) << "Ceres's own lines reached stderr";
  EXPECT_NE(std::string::npos, r.termination.find("evaluation budget reached")) << r.termination;
}

// A parameter that no residual depends on gets no 1-sigma (null), not the zero the pseudo-inverse
// gives it, which would read as perfect precision; the other keeps the textbook one, here from the
// one-parameter problem r_i = a_i x + c_i: sigma_x^2 = s^2 / sum a_i^2 with s^2 = cost / (m - 2),
// and sigma_E_b = E_b sigma_x (x = ln E_b / 220 MPa).
TEST(Fit, AParameterNoResidualDependsOnHasNoOneSigmaAndTheOtherKeepsItsOwn) {
  for (const std::string method : {"ceres", "nlopt"}) {
    LinearObjective o(std::vector<double>(LinearObjective::kA.size(), 0.0));
    FitOptions opt;
    opt.method = method;
    opt.max_evaluations = 30;
    const FitResult r = Fit(o, opt);
    double aa = 0, ac = 0;
    for (std::size_t i = 0; i < LinearObjective::kA.size(); ++i) {
      aa += LinearObjective::kA[i] * LinearObjective::kA[i];
      ac += LinearObjective::kA[i] * LinearObjective::kC[i];
    }
    const double x = -ac / aa;
    ASSERT_NEAR(x, std::log(r.values[0] / 220.0), 0.02 * std::log(3000.0 / 10.0)) << method << ": " << r.termination;
    const double s2 = r.cost / static_cast<double>(LinearObjective::kA.size() - 2);
    EXPECT_NEAR(r.sigma[0], r.values[0] * std::sqrt(s2 / aa), 1e-3 * r.sigma[0]) << method;
    EXPECT_TRUE(std::isnan(r.sigma[1])) << method << ": sigma_c's 1-sigma is " << r.sigma[1];
    EXPECT_NE(std::string::npos, r.sigma_unavailable.find("sigma_c")) << method << ": " << r.sigma_unavailable;
    const nlohmann::json j = r.ToJson(o.space());
    EXPECT_TRUE(j.at("sigma_c_MPa_sigma").is_null()) << method;
    EXPECT_TRUE(j.at("E_b_MPa_sigma").is_number()) << method;
  }
}

}  // namespace
}  // namespace agglofit::testing
