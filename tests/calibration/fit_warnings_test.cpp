// The warnings a fit gives about its own result (fit_warnings.h), on curves whose shape is known.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "agglofit/calibration/fit_warnings.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::calibration;

std::vector<double> Grid(std::size_t n, double end) {
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = end * static_cast<double>(i) / static_cast<double>(n - 1);
  return x;
}

// A brittle curve: linear to its peak at x_peak, then a linear fall to `residual` x peak at the end.
std::vector<double> Brittle(const std::vector<double>& x, double x_peak, double peak, double residual) {
  std::vector<double> y;
  for (double v : x)
    y.push_back(v <= x_peak ? peak * v / x_peak
                            : peak * (1.0 - (1.0 - residual) * (v - x_peak) / (x.back() - x_peak)));
  return y;
}

std::vector<double> Rising(const std::vector<double>& x, double slope) {
  std::vector<double> y;
  for (double v : x) y.push_back(slope * v);
  return y;
}

TEST(FitWarnings, ATabletStillRisingWhereTheDataHaveBrokenIsTheUnbrokenPlateau) {
  const std::vector<double> x = Grid(60, 0.04);
  // Its peak on a grid point, then a fall to 60 % of it at the window's end: by 40 %.
  const std::vector<double> data = Brittle(x, x[41], 0.85e6, 0.6);
  const auto w = UnbrokenFitWarning(x, data, Rising(x, 30e6));
  ASSERT_TRUE(w.has_value());
  EXPECT_NE(w->find("fall by 40 %"), std::string::npos) << *w;
}

TEST(FitWarnings, AFitThatBreaksOrDataThatDoNotFallGiveNoPlateauWarning) {
  const std::vector<double> x = Grid(60, 0.04);
  const std::vector<double> data = Brittle(x, 0.028, 0.85e6, 0.6);
  // The fitted tablets break too, one grid step before the window's end.
  EXPECT_FALSE(UnbrokenFitWarning(x, data, Brittle(x, x[58], 1.0e6, 0.99)).has_value());
  // The data fall by 5 % only: no break to compare with (a ductile material).
  EXPECT_FALSE(UnbrokenFitWarning(x, Brittle(x, 0.028, 0.85e6, 0.95), Rising(x, 30e6)).has_value());
  // Data rising to the end.
  EXPECT_FALSE(UnbrokenFitWarning(x, Rising(x, 20e6), Rising(x, 30e6)).has_value());
  EXPECT_THROW(UnbrokenFitWarning(x, data, std::vector<double>(10, 1.0)), std::invalid_argument);
}

TEST(FitWarnings, OnlyASigmaBeyondItsValueIsCalledUndetermined) {
  const ParameterSpace space = ParameterSpace::Default();
  FitResult r;
  r.values = {2845.0, 10.2};
  r.sigma = {3456.0, 3.9};
  std::vector<std::string> w = WideSigmaWarnings(space, r);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("E_b"), std::string::npos) << w[0];
  r.sigma = {std::numeric_limits<double>::quiet_NaN(), 10.2};  // unavailable, and equal to the value
  EXPECT_TRUE(WideSigmaWarnings(space, r).empty());
}

// The lowest feasible cost among the evaluations is named when it is below the result's, and only
// then; an infeasible point (its cost meaningless) never is.
TEST(FitWarnings, AnEvaluatedPointCheaperThanTheResultIsNamed) {
  const ParameterSpace space = ParameterSpace::Default();
  FitResult r;
  r.values = {174.8, 5.605};
  r.cost = 43.0;
  const auto point = [](double eb, double sc, double cost, bool ok) {
    Evaluation e;
    e.values = {eb, sc};
    e.cost = cost;
    e.ok = ok;
    return e;
  };
  const Evaluation result = point(174.8, 5.605, 43.0, true), worse = point(205.0, 5.6, 60.0, true),
                   cheaper = point(207.4, 5.605, 36.9, true), cheapest_but_failed = point(300.0, 5.0, 1.0, false);
  EXPECT_FALSE(BetterPointWarning(space, r, {&result, &worse, &cheapest_but_failed}).has_value());
  const std::optional<std::string> w = BetterPointWarning(space, r, {&result, &worse, &cheaper, &cheapest_but_failed});
  ASSERT_TRUE(w.has_value());
  EXPECT_NE(w->find("E_b 207"), std::string::npos) << *w;
  EXPECT_NE(w->find("36.9"), std::string::npos) << *w;
  EXPECT_NE(w->find("43"), std::string::npos) << *w;
}

}  // namespace
}  // namespace agglofit::testing
