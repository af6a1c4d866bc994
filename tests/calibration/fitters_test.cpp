// The Ceres fitter on an objective known in closed form (no DEM): residuals linear in the fitter's
// coordinates, so the least-squares minimum follows from the normal equations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "agglofit/calibration/fitters.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::calibration;

// An objective known in closed form: its residuals at a point, the points in the order first asked.
class ClosedFormObjective : public Objective {
 public:
  explicit ClosedFormObjective(std::size_t residuals) : space_(ParameterSpace::Default()), m_(residuals) {}
  const Evaluation& Evaluate(const std::vector<double>& values) override {
    auto it = cache_.find(values);
    if (it != cache_.end()) return it->second;
    Evaluation e;
    e.values = values;
    e.ok = true;
    e.residuals = Residuals(values);
    for (double r : e.residuals) e.cost += r * r;
    order_.push_back(values);
    return cache_.emplace(values, e).first->second;
  }
  bool Cached(const std::vector<double>& values) const override { return cache_.count(values) > 0; }
  bool Asked(const std::vector<double>& values) const override { return Cached(values); }
  std::size_t asked() const override { return cache_.size(); }
  std::size_t residual_count() const override { return m_; }
  std::size_t simulations() const override { return cache_.size(); }
  std::size_t evaluations() const override { return cache_.size(); }
  const ParameterSpace& space() const override { return space_; }
  std::optional<Eigen::MatrixXd> PackingScatter(const Evaluation&) const override { return std::nullopt; }
  std::vector<bool> AfterPeak() const override { return std::vector<bool>(m_, false); }
  const std::vector<std::vector<double>>& order() const { return order_; }
  double CostAt(const std::vector<double>& values) const { return cache_.at(values).cost; }

 protected:
  virtual std::vector<double> Residuals(const std::vector<double>& values) const = 0;

 private:
  ParameterSpace space_;
  std::size_t m_;
  std::map<std::vector<double>, Evaluation> cache_;
  std::vector<std::vector<double>> order_;
};

// r_i = a_i ln(E_b / 220 MPa) + b_i ln(sigma_c / 12 MPa) + c_i: linear in u (E_b and sigma_c are log
// parameters), with its least-squares minimum where the fitted logs solve the 2x2 normal equations.
// With all b_i = 0, sigma_c changes nothing, as on the plateau of unbroken bonds.
class LinearObjective final : public ClosedFormObjective {
 public:
  explicit LinearObjective(std::vector<double> b = kB) : ClosedFormObjective(kA.size()), b_(std::move(b)) {}
  static inline const std::vector<double> kA{1.0, 2.0, -1.0, 0.5}, kB{0.5, -1.0, 1.0, 2.0}, kC{0.1, -0.2, 0.05, 0.3};

 private:
  std::vector<double> b_;
  std::vector<double> Residuals(const std::vector<double>& values) const override {
    const double x = std::log(values[0] / 220.0), y = std::log(values[1] / 12.0);
    std::vector<double> r;
    for (std::size_t i = 0; i < kA.size(); ++i) r.push_back(kA[i] * x + b_[i] * y + kC[i]);
    return r;
  }
};

// LinearObjective's residuals plus a fixed pseudo-random term of amplitude 0.05 per point, as the
// order of bond breakages adds to a DEM curve: near the minimum, steps of the size of that noise
// raise the cost and are rejected.
class NoisyObjective final : public ClosedFormObjective {
 public:
  NoisyObjective() : ClosedFormObjective(LinearObjective::kA.size()) {}

 private:
  std::vector<double> Residuals(const std::vector<double>& values) const override {
    const double x = std::log(values[0] / 220.0), y = std::log(values[1] / 12.0);
    std::uint64_t h = 0x9e3779b97f4a7c15ull;
    for (double v : values) {
      std::uint64_t bits = 0;
      std::memcpy(&bits, &v, sizeof bits);
      h = (h ^ bits) * 0xbf58476d1ce4e5b9ull;
      h ^= h >> 31;
    }
    std::vector<double> r;
    for (std::size_t i = 0; i < LinearObjective::kA.size(); ++i) {
      h = (h ^ (h >> 29)) * 0x94d049bb133111ebull;
      const double noise = static_cast<double>(h >> 11) * 0x1.0p-53 * 2.0 - 1.0;
      r.push_back(LinearObjective::kA[i] * x + LinearObjective::kB[i] * y + LinearObjective::kC[i] + 0.05 * noise);
    }
    return r;
  }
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

// The Ceres fitter's defaults with a budget of `evaluations`.
FitOptions CeresOptions(std::size_t evaluations) {
  FitOptions opt;
  opt.method = "ceres";
  opt.max_evaluations = evaluations;
  return opt;
}

TEST(CeresFit, ReachesTheClosedFormMinimumOfALinearProblem) {
  LinearObjective o;
  const FitOptions opt = CeresOptions(30);
  const FitResult r = Fit(o, opt);
  const auto [x, y] = LinearMinimum();
  // The fit stops once its step in u is below the tolerance: in ln(value) that is the tolerance
  // times the log range of each parameter (10-3000 MPa, 1-100 MPa).
  EXPECT_NEAR(x, std::log(r.values[0] / 220.0), opt.tolerance * std::log(3000.0 / 10.0)) << r.termination;
  EXPECT_NEAR(y, std::log(r.values[1] / 12.0), opt.tolerance * std::log(100.0 / 1.0)) << r.termination;
}

TEST(CeresFit, ABudgetEndingInsideAJacobianStopsWithItsReasonAndNothingOnStderr) {
  LinearObjective o;
  // The start and its two slope points, one step, then the slope at the step's point: the fourth
  // point is the last, so that Jacobian finds no evaluation left and Ceres' evaluation fails.
  const FitOptions opt = CeresOptions(4);
  ::testing::internal::CaptureStderr();
  const FitResult r = Fit(o, opt);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ("", err) << "Ceres's own lines reached stderr";
  EXPECT_NE(std::string::npos, r.termination.find("evaluation budget reached")) << r.termination;
}

// A trial closer than Ceres's step tolerance to a point already simulated is not simulated: the trial
// Ceres stops at (it tests the step after evaluating its candidate), and the near copies of a rejected
// step that Levenberg-Marquardt tries while its damping grows. Every point asked for that is not a
// slope point lies farther than tol (|x| + tol) from every such point before it (x: the accepted
// point, the last one whose slopes were taken), and the fit still says why it stopped.
TEST(CeresFit, SimulatesNoTrialWithinTheToleranceOfAnEarlierPoint) {
  LinearObjective linear;
  NoisyObjective noisy;
  for (ClosedFormObjective* o : std::vector<ClosedFormObjective*>{&linear, &noisy}) {
    const FitOptions opt = CeresOptions(60);
    const FitResult r = Fit(*o, opt);
    ASSERT_NE(std::string::npos, r.termination.find("Parameter tolerance reached")) << r.termination;
    const std::vector<std::vector<double>>& order = o->order();
    const auto distance = [](const std::vector<double>& a, const std::vector<double>& b) {
      double d2 = 0;
      for (std::size_t k = 0; k < a.size(); ++k) d2 += (a[k] - b[k]) * (a[k] - b[k]);
      return std::sqrt(d2);
    };
    std::vector<std::vector<double>> trials;  // u of the points asked for that are not slope points
    std::vector<double> accepted;
    for (std::size_t i = 0; i < order.size(); ++i) {
      const std::vector<double> u = o->space().Normalised(order[i]);
      const bool slope_point = !trials.empty() && std::abs(distance(u, trials.back()) - opt.step) < 1e-9;
      if (slope_point) {
        accepted = trials.back();
        continue;
      }
      if (!accepted.empty()) {
        const double x = distance(accepted, std::vector<double>(u.size(), 0.0));
        for (const std::vector<double>& t : trials)
          EXPECT_GT(distance(u, t), 0.99 * opt.tolerance * (x + opt.tolerance))
              << "point " << i + 1 << " is within the step tolerance of an earlier trial";
      }
      trials.push_back(u);
    }
  }
}

// Levenberg-Marquardt takes the Jacobian where a step was accepted, and an accepted step lowers the
// cost: a slope is worth its n DEM runs only at a point better than every point before it. A rejected
// trial (Ceres' projected line search along a step, by default with the gradient at each trial) must
// cost its one point and no slope.
TEST(CeresFit, TakesSlopesOnlyWhereTheCostFell) {
  NoisyObjective o;
  const FitOptions opt = CeresOptions(60);
  const FitResult r = Fit(o, opt);
  const std::vector<std::vector<double>>& order = o.order();
  // The forward-difference point along axis k of a point (the step goes inwards at an upper bound).
  const auto slope_point = [&](const std::vector<double>& values, std::size_t k) {
    std::vector<double> u = o.space().Normalised(values);
    u[k] += u[k] + opt.step <= 1.0 ? opt.step : -opt.step;
    return o.space().Values(u);
  };
  const auto near = [](const std::vector<double>& a, const std::vector<double>& b) {
    for (std::size_t k = 0; k < a.size(); ++k)
      if (std::abs(a[k] - b[k]) > 1e-9 * std::abs(b[k])) return false;
    return true;
  };
  const auto asked_after = [&](std::size_t i, const std::vector<double>& p) {
    return std::any_of(order.begin() + static_cast<std::ptrdiff_t>(i) + 1, order.end(),
                       [&](const std::vector<double>& q) { return near(q, p); });
  };
  const auto asked_before = [&](std::size_t i, const std::vector<double>& p) {
    for (std::size_t j = 0; j < i; ++j)
      for (std::size_t k = 0; k < p.size(); ++k)
        if (near(p, slope_point(order[j], k))) return true;
    return false;
  };
  std::size_t slopes = 0, rejected = 0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < order.size(); ++i) {
    if (asked_before(i, order[i])) continue;  // a slope's point, not a trial
    const double cost = o.CostAt(order[i]);
    if (asked_after(i, slope_point(order[i], 0))) {
      ++slopes;
      EXPECT_LT(cost, best) << "a slope taken at point " << i + 1 << " (cost " << cost << "), worse than an earlier trial (" << best << ")";
    } else if (cost >= best) {
      ++rejected;
    }
    best = std::min(best, cost);
  }
  EXPECT_GE(slopes, 2u);
  EXPECT_GE(rejected, 1u) << "no trial was rejected: the test does not reach its case";
  // The fit still ends at the linear problem's minimum, to within what the noise allows.
  const auto [x, y] = LinearMinimum();
  EXPECT_NEAR(x, std::log(r.values[0] / 220.0), 0.05) << r.termination;
  EXPECT_NEAR(y, std::log(r.values[1] / 12.0), 0.05) << r.termination;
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
