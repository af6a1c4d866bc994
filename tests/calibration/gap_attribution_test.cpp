// What an effect explains beyond the base parameters (calibration/gap/attribution.h): closed forms on
// small bases, an effect the base can mimic, and the chi-square law of a signature that explains only
// noise.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "agglofit/calibration/gap/attribution.h"

namespace agglofit::testing {
namespace {

using agglofit::calibration::gap::Explained;
using agglofit::calibration::gap::ExplainBeyondBase;

Eigen::VectorXd Unit(int n, int i) { return Eigen::VectorXd::Unit(n, i); }

TEST(GapAttribution, AnEffectOutsideTheBaseExplainsItsOrthogonalPart) {
  // J = e1, g = e1 + e2, r = 3 J + 2 g = 5 e1 + 2 e2: beyond J the residual is 2 e2 and the signature
  // e2, so the effect's step is -2 and it explains 4 of |r|^2 = 29.
  const int n = 5;
  Eigen::MatrixXd J(n, 1), g(n, 1);
  J.col(0) = Unit(n, 0);
  g.col(0) = Unit(n, 0) + Unit(n, 1);
  const Eigen::VectorXd r = 5 * Unit(n, 0) + 2 * Unit(n, 1);
  const Explained e = ExplainBeyondBase(r, J, g);
  EXPECT_DOUBLE_EQ(29.0, e.total);
  EXPECT_NEAR(4.0, e.beyond_base, 1e-12);
  EXPECT_NEAR(4.0 / 29.0, e.fraction, 1e-12);
  ASSERT_EQ(1, e.step.size());
  EXPECT_NEAR(-2.0, e.step(0), 1e-12);
  EXPECT_NEAR(1.0, e.signature_norm, 1e-12);
  EXPECT_NEAR(4.0 - std::log(5.0), e.bic_gain, 1e-12);
}

TEST(GapAttribution, AnEffectTheBaseCanMimicExplainsNothing) {
  const int n = 8;
  Eigen::MatrixXd J(n, 2), g(n, 1);
  J.col(0) = Eigen::VectorXd::LinSpaced(n, 0.0, 1.0);
  J.col(1) = Eigen::VectorXd::Ones(n);
  g.col(0) = 3.0 * J.col(0) - 0.5 * J.col(1);  // a change E_b and sigma_c can make too
  Eigen::VectorXd r = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0).array().square();
  const Explained e = ExplainBeyondBase(r, J, g);
  EXPECT_EQ(0.0, e.beyond_base);
  EXPECT_EQ(0.0, e.signature_norm);
  EXPECT_LT(e.bic_gain, 0.0);
}

TEST(GapAttribution, WithoutABaseTheWholeResidualAlongTheSignatureCounts) {
  const int n = 4;
  Eigen::MatrixXd none(n, 0), g(n, 1);
  g.col(0) << 1, 1, 0, 0;
  Eigen::VectorXd r(n);
  r << 1, 3, 5, 0;  // along g: (1 + 3) / sqrt(2), squared 8
  const Explained e = ExplainBeyondBase(r, none, g);
  EXPECT_NEAR(8.0, e.beyond_base, 1e-12);
  EXPECT_NEAR(-2.0, e.step(0), 1e-12);
}

// With unit weights, a residual of pure noise and any fixed signature give a drop that is chi-square
// with q degrees of freedom: mean q, and above the 95 % quantile 3.84 (q = 1) in 5 % of the draws.
TEST(GapAttribution, ASignatureThatMeetsOnlyNoiseExplainsAChiSquareAmount) {
  const int n = 60, trials = 4000;
  std::mt19937_64 rng(20261215);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd J(n, 2), g(n, 1), g2(n, 2);
  for (int k = 0; k < n; ++k) {
    J(k, 0) = normal(rng);
    J(k, 1) = normal(rng);
    g(k, 0) = normal(rng);
    g2(k, 0) = g(k, 0);
    g2(k, 1) = normal(rng);
  }
  double mean1 = 0.0, mean2 = 0.0;
  int above = 0;
  for (int t = 0; t < trials; ++t) {
    Eigen::VectorXd r(n);
    for (int k = 0; k < n; ++k) r(k) = normal(rng);
    const double d1 = ExplainBeyondBase(r, J, g).beyond_base;
    mean1 += d1 / trials;
    above += d1 > 3.841;
    mean2 += ExplainBeyondBase(r, J, g2).beyond_base / trials;
  }
  // Standard errors: sqrt(2 / trials) = 0.022 for q = 1, 0.032 for q = 2; binomial sd 0.0034.
  EXPECT_NEAR(1.0, mean1, 4 * 0.022);
  EXPECT_NEAR(2.0, mean2, 4 * 0.032);
  EXPECT_NEAR(0.05, static_cast<double>(above) / trials, 4 * 0.0034);
}

TEST(GapAttribution, TheNoiseLevelOfCorrelatedNoiseIsWhatCorrelatedNoiseExplains) {
  // Noise correlated along the curve (a packing shifts a whole peak): e = L z with S = L L'. The drop
  // that a signature "explains" of pure noise must average tr(P S) with sd sqrt(2 tr((P S)^2)), which
  // for this S is far from the unit-weight chi-square (mean q = 1).
  const int n = 30, trials = 4000;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd S(n, n), J(n, 1), g(n, 1);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) S(a, b) = std::exp(-std::abs(a - b) / 8.0);
  const Eigen::MatrixXd L = S.llt().matrixL();
  for (int k = 0; k < n; ++k) {
    J(k, 0) = 1.0;
    g(k, 0) = std::sin(0.2 * k);
  }
  const auto level = agglofit::calibration::gap::ExplainedByNoise(J, g, S);
  double mean = 0.0, sq = 0.0;
  for (int t = 0; t < trials; ++t) {
    Eigen::VectorXd z(n);
    for (int k = 0; k < n; ++k) z(k) = normal(rng);
    const double d = ExplainBeyondBase(L * z, J, g).beyond_base;
    mean += d / trials;
    sq += d * d / trials;
  }
  const double sd = std::sqrt(sq - mean * mean);
  EXPECT_GT(level.mean, 2.0);  // correlation concentrates the noise on slow signatures
  EXPECT_NEAR(level.mean, mean, 4 * level.sd / std::sqrt(trials));
  EXPECT_NEAR(level.sd, sd, 0.1 * level.sd);
  EXPECT_NEAR(3.0, level.Z(level.mean + 3.0 * level.sd), 1e-12);
  // An effect the base can mimic explains nothing of the noise either.
  EXPECT_EQ(0.0, agglofit::calibration::gap::ExplainedByNoise(J, 2.0 * J, S).mean);
}

TEST(GapAttribution, TheNoiseLeftByTheBaseFitIsTheNoiseOutsideItsSensitivities) {
  // White noise leaves n - p of its n variance units after a fit of p parameters; noise that only
  // moves the curve along the base sensitivities (a stronger or stiffer packing) leaves nothing.
  const int n = 12;
  Eigen::MatrixXd J(n, 2);
  J.col(0) = Eigen::VectorXd::LinSpaced(n, 0.0, 1.0);
  J.col(1) = Eigen::VectorXd::Ones(n);
  EXPECT_NEAR(n - 2.0, agglofit::calibration::gap::NoiseLeftByBase(J, Eigen::MatrixXd::Identity(n, n)), 1e-10);
  EXPECT_NEAR(0.0, agglofit::calibration::gap::NoiseLeftByBase(J, J * J.transpose()), 1e-10);
}

TEST(GapAttribution, MismatchedSizesAreRefused) {
  EXPECT_THROW(ExplainBeyondBase(Eigen::VectorXd::Zero(3), Eigen::MatrixXd::Zero(4, 1), Eigen::MatrixXd::Zero(3, 1)),
               std::invalid_argument);
  EXPECT_THROW(ExplainBeyondBase(Eigen::VectorXd::Zero(3), Eigen::MatrixXd::Zero(3, 1), Eigen::MatrixXd::Zero(3, 0)),
               std::invalid_argument);
}

}  // namespace
}  // namespace agglofit::testing
