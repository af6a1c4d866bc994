// The hysteretic normal law (paper Eq. 2-5, 8) against the piecewise-linear cycle drawn by hand.
#include "agglofit/engine/laws/hysteretic_normal.h"

#include "test_util.h"

namespace agglofit::testing {
namespace {

// Table 1 means: k1 = 3e4, k2 = 1.2e5 (e = 0.5), kc = 300 N/m.
const HystereticStiffness kTable1{3e4, 1.2e5, 300.0};

TEST(HystereticNormal, LoadingFollowsK1) {
  double d0 = 0.0;
  for (double delta : {1e-7, 5e-7, 2e-6}) {
    const double f = HystereticNormalForce(kTable1, delta, d0);
    ExpectRelNear(3e4 * delta, f, 1e-14, "virgin loading force k1 delta");
  }
}

TEST(HystereticNormal, ResidualOverlapIsDeltaMaxTimesOneMinusK1OverK2) {
  // Unloading line through (delta_max, k1 delta_max) with slope k2 reaches zero at
  // delta_max - k1 delta_max / k2 = delta_max (1 - k1/k2) = 0.75 delta_max.
  double d0 = 0.0;
  HystereticNormalForce(kTable1, 2e-6, d0);
  ExpectRelNear(1.5e-6, d0, 1e-14, "plastic overlap after loading to 2 um");
  EXPECT_NEAR(0.0, HystereticNormalForce(kTable1, 1.5e-6, d0), 1e-12) << "force at the residual overlap";
}

TEST(HystereticNormal, UnloadingAndReloadingFollowK2) {
  double d0 = 0.0;
  const double f_max = HystereticNormalForce(kTable1, 2e-6, d0);
  const double f_un = HystereticNormalForce(kTable1, 1.8e-6, d0);
  ExpectRelNear(1.2e5, (f_max - f_un) / 0.2e-6, 1e-9, "unloading slope");
  const double f_re = HystereticNormalForce(kTable1, 1.9e-6, d0);
  ExpectRelNear(1.2e5, (f_re - f_un) / 0.1e-6, 1e-9, "reloading slope below the previous maximum");
  // Past the previous maximum the plastic line k1 delta takes over again.
  ExpectRelNear(3e4 * 2.5e-6, HystereticNormalForce(kTable1, 2.5e-6, d0), 1e-14, "loading beyond delta_max");
}

TEST(HystereticNormal, AdhesiveBranchAndPullOff) {
  // After loading to delta_max = 2 um (delta_n0 = 1.5 um) the elastic line k2 (delta - 1.5 um) meets the
  // adhesive line -kc delta at delta* = k2 delta_n0 / (k2 + kc) = 1.2e5 * 1.5e-6 / 1.203e5: the largest
  // attraction (pull-off) is kc delta* = 300 * 1.49626e-6 N. Below delta* the force follows -kc delta.
  double d0 = 0.0;
  HystereticNormalForce(kTable1, 2e-6, d0);
  const double delta_star = 1.2e5 * 1.5e-6 / (1.2e5 + 300.0);
  double most_negative = 0.0;
  for (int k = 0; k <= 2000; ++k) {
    const double delta = 2e-6 * (1.0 - k / 2000.0);
    if (delta <= 0) break;
    const double f = HystereticNormalForce(kTable1, delta, d0);
    most_negative = std::min(most_negative, f);
    if (delta < delta_star) ExpectRelNear(-300.0 * delta, f, 1e-9, "adhesive branch -kc delta");
  }
  ExpectRelNear(-300.0 * delta_star, most_negative, 2e-3, "pull-off force (sampled every 1 nm)");
}

TEST(HystereticNormal, ReloadingFromTheAdhesiveBranchStartsAtTheShiftedPlasticOverlap) {
  // On the adhesive branch delta_n0 = delta (1 + kc/k2), so reloading from there is elastic (slope k2).
  double d0 = 0.0;
  HystereticNormalForce(kTable1, 2e-6, d0);
  const double f1 = HystereticNormalForce(kTable1, 0.5e-6, d0);
  ExpectRelNear(0.5e-6 * (1 + 300.0 / 1.2e5), d0, 1e-12, "plastic overlap on the adhesive branch");
  const double f2 = HystereticNormalForce(kTable1, 0.6e-6, d0);
  ExpectRelNear(1.2e5, (f2 - f1) / 0.1e-6, 1e-9, "reloading slope from the adhesive branch");
}

}  // namespace
}  // namespace agglofit::testing
