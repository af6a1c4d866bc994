// The particle size distribution and its reference equivalent radius.
#include "agglofit/engine/psd.h"

#include <algorithm>
#include <numeric>

#include "test_util.h"

namespace agglofit::testing {
namespace {

TEST(TruncatedNormalPsd, SamplesStayInRangeAndMatchTheTruncatedMean) {
  // Truncating N(20, 7.5) um to [5, 36] um: a = -2, b = 2.1333; the mean shifts by
  // sd (phi(a) - phi(b)) / (Phi(b) - Phi(a)) = 7.5 (0.053991 - 0.040987) / (0.983551 - 0.022750) = +0.1015 um.
  Rng rng(7);
  const TruncatedNormalPsd psd;
  const std::vector<double> r = SampleRadii(psd, 200000, rng);
  EXPECT_GE(*std::min_element(r.begin(), r.end()), 5e-6);
  EXPECT_LE(*std::max_element(r.begin(), r.end()), 36e-6);
  const double mean = std::accumulate(r.begin(), r.end(), 0.0) / r.size();
  // Standard error of the mean: about 7e-6 / sqrt(2e5) = 1.6e-8 m; allow 4 of them.
  EXPECT_NEAR(20.1015e-6, mean, 6.4e-8);
  EXPECT_NEAR(20.1015e-6, MeanRadius(psd), 1e-9) << "quadrature mean";
}

TEST(TruncatedNormalPsd, SameSeedSameRadii) {
  Rng a(42), b(42);
  EXPECT_EQ(SampleRadii({}, 1000, a), SampleRadii({}, 1000, b));
}

TEST(TruncatedNormalPsd, MeanEquivalentRadiusOfAMonodisperseSampleIsHalfTheRadius) {
  TruncatedNormalPsd mono{20e-6, 0.0, 5e-6, 36e-6};
  EXPECT_DOUBLE_EQ(10e-6, MeanEquivalentRadius(mono));
  // A narrow PSD tends to the same value: r* = r/2 + O(sd^2 / r).
  TruncatedNormalPsd narrow{20e-6, 0.05e-6, 5e-6, 36e-6};
  EXPECT_NEAR(10e-6, MeanEquivalentRadius(narrow), 1e-9);
}

TEST(TruncatedNormalPsd, MeanEquivalentRadiusMatchesMonteCarlo) {
  Rng rng(3);
  const std::vector<double> r = SampleRadii({}, 400000, rng);
  double s = 0.0;
  for (std::size_t k = 0; k + 1 < r.size(); k += 2) s += r[k] * r[k + 1] / (r[k] + r[k + 1]);
  const double mc = s / (r.size() / 2);
  // Spread of r* is about 3.5 um, so the Monte Carlo standard error is 3.5e-6 / sqrt(2e5) = 8e-9 m.
  EXPECT_NEAR(mc, MeanEquivalentRadius({}), 3.2e-8);
}

}  // namespace
}  // namespace agglofit::testing
