// The gap diagnosis' curve regions (calibration/gap/regions.h) on a curve whose region boundaries are
// known in closed form, and the split of a misfit by region.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "agglofit/calibration/gap/regions.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::calibration::gap;

// A piecewise curve: a quadratic toe up to x1 (slope s x / x1), a line of slope s up to x2, a concave
// rise to the peak at x3 (slope s (1 - (x - x2) / L), L = x3 - x2), a linear drop to 0.2 of the peak
// at x4, a flat tail.
struct Analytic {
  double s = 30e6, x1 = 0.006, x2 = 0.016, x3 = 0.026, x4 = 0.034;
  double L() const { return x3 - x2; }
  double y1() const { return s * x1 / 2; }
  double y2() const { return y1() + s * (x2 - x1); }
  double yp() const { return y2() + s * L() / 2; }
  double operator()(double x) const {
    if (x < x1) return s * x * x / (2 * x1);
    if (x < x2) return y1() + s * (x - x1);
    if (x < x3) return y2() + s * (x - x2) - s * (x - x2) * (x - x2) / (2 * L());
    if (x < x4) return yp() - 0.8 * yp() * (x - x3) / (x4 - x3);
    return 0.2 * yp();
  }
};

TEST(GapRegions, TheBoundariesOfAPiecewiseCurveAreFoundWhereItsClosedFormPutsThem) {
  const Analytic c;
  std::vector<double> x, y;
  const int n = 201;
  const double h = 0.05 / (n - 1);
  for (int k = 0; k < n; ++k) {
    x.push_back(k * h);
    y.push_back(c(k * h));
  }
  const CurveRegions r = FindRegions(x, y);
  ASSERT_EQ(6u, r.spans.size());
  // Where each region begins, from the defaults (toe 0.5 s_max, linear 0.7 s_max, peak 0.95, drop 0.5):
  const double linear_from = 0.5 * c.x1;                                   // slope s x / x1 = 0.5 s
  const double pre_peak_from = c.x2 + 0.3 * c.L();                         // slope falls to 0.7 s
  const double peak_from = c.x3 - std::sqrt(2 * 0.05 * c.yp() * c.L() / c.s);  // y = 0.95 y_p
  const double drop_from = c.x3 + 0.05 / 0.8 * (c.x4 - c.x3);              // y falls below 0.95 y_p
  const double tail_from = c.x3 + 0.5 / 0.8 * (c.x4 - c.x3);               // y falls below 0.5 y_p
  const double expected[6] = {0.0, linear_from, pre_peak_from, peak_from, drop_from, tail_from};
  for (int i = 0; i < 6; ++i) {
    ASSERT_LT(r.spans[i].begin, r.spans[i].end) << RegionName(r.spans[i].region) << " is empty";
    EXPECT_NEAR(expected[i], x[r.spans[i].begin], 2 * h) << RegionName(r.spans[i].region);
  }
  EXPECT_NEAR(c.x3, x[r.peak_index], h);
  // The spans tile the grid in curve order.
  EXPECT_EQ(0u, r.spans.front().begin);
  EXPECT_EQ(static_cast<std::size_t>(n), r.spans.back().end);
  for (int i = 1; i < 6; ++i) EXPECT_EQ(r.spans[i - 1].end, r.spans[i].begin);
}

TEST(GapRegions, AWindowEndingAtThePeakHasNoDropAndNoTail) {
  const Analytic c;
  std::vector<double> x, y;
  for (int k = 0; k <= 100; ++k) {
    x.push_back(c.x3 * k / 100.0);
    y.push_back(c(x.back()));
  }
  const CurveRegions r = FindRegions(x, y);
  EXPECT_EQ(r.spans[4].begin, r.spans[4].end);
  EXPECT_EQ(r.spans[5].begin, r.spans[5].end);
  EXPECT_THROW(FindRegions({0.0, 1.0}, {0.0, 1.0}), std::invalid_argument);
}

TEST(GapRegions, AMisfitSplitsByRegionWithItsSignAndShare) {
  const Analytic c;
  std::vector<double> x, y;
  for (int k = 0; k < 201; ++k) {
    x.push_back(0.05 * k / 200.0);
    y.push_back(c(x.back()));
  }
  const CurveRegions r = FindRegions(x, y);
  // The model 1 weight above the data in the toe, 2 below it at the peak, exact elsewhere: the
  // shares are n_toe : 4 n_peak of n_toe + 4 n_peak.
  std::vector<double> res(x.size(), 0.0);
  const auto& toe = r.spans[0];
  const auto& peak = r.spans[3];
  for (std::size_t k = toe.begin; k < toe.end; ++k) res[k] = 1.0;
  for (std::size_t k = peak.begin; k < peak.end; ++k) res[k] = -2.0;
  const double nt = static_cast<double>(toe.end - toe.begin), np = static_cast<double>(peak.end - peak.begin);
  const std::vector<RegionMisfit> m = Localise(r, x, res);
  ASSERT_EQ(6u, m.size());
  EXPECT_DOUBLE_EQ(nt / (nt + 4 * np), m[0].share);
  EXPECT_DOUBLE_EQ(4 * np / (nt + 4 * np), m[3].share);
  EXPECT_DOUBLE_EQ(1.0, m[0].mean);
  EXPECT_DOUBLE_EQ(1.0, m[0].positive_fraction);
  EXPECT_DOUBLE_EQ(-2.0, m[3].mean);
  EXPECT_DOUBLE_EQ(2.0, m[3].rms);
  EXPECT_DOUBLE_EQ(0.0, m[3].positive_fraction);
  for (int i : {1, 2, 4, 5}) EXPECT_EQ(0.0, m[i].share) << RegionName(m[i].region);
  EXPECT_FALSE(m[3].too_few_points);  // about 19 grid points
  // A grid too coarse for a region flags it.
  RegionThresholds strict;
  strict.min_points = 1000;
  for (const RegionMisfit& f : Localise(r, x, res, strict)) EXPECT_TRUE(f.too_few_points) << RegionName(f.region);
}

}  // namespace
}  // namespace agglofit::testing
