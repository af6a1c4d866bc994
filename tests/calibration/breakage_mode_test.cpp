// Breakage-mode classifier: features of analytic sigma_1(dL/D) shapes against hand-computed values, the
// class of each shape, the simulation extras, the extras reader, and the shipped Fig. 11 twin curves.
#include <cmath>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <utility>

#include <unistd.h>

#include "agglofit/calibration/breakage_mode.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::protocol;

using namespace agglofit::calibration;

constexpr double kStep = 1e-5;   // dL/D spacing of the analytic curves
constexpr double kMPa = 1e6;
constexpr double kSlope = 50.0;  // rise of the analytic curves [MPa per unit dL/D]: 1 MPa at dL/D 0.02

Curve Sample(double end, const std::function<double(double)>& sigma_MPa) {
  Curve c;
  c.source = "analytic";
  for (int k = 0; k * kStep <= end + 1e-12; ++k) {
    c.dLD.push_back(k * kStep);
    c.sigma1.push_back(sigma_MPa(k * kStep) * kMPa);
  }
  return c;
}

// Linear rise to 1 MPa at dL/D 0.02, then a step down to 20 % of it, held to 0.04.
Curve StepDrop() {
  return Sample(0.04, [](double x) { return x <= 0.02 ? kSlope * x : 0.2; });
}

// Linear rise at kSlope to x1, a parabolic cap sigma = 1 - c (x - xp)^2 tangent to it (c = kSlope / 2d,
// d = xp - x1 = 0.012, so x1 = 0.02 - d/2 = 0.014 and xp = 0.026), continued after the peak until its
// slope is -25 MPa (at x2 = xp + 25 / 2c = 0.032, sigma 0.925), then a straight decline at -25 MPa to
// 0.3 MPa (at dL/D 0.057).
constexpr double kCapHalf = 0.012, kCapPeak = 0.026, kCapCurv = kSlope / (2 * kCapHalf), kDecline = 25.0;
Curve RoundPeak() {
  return Sample(0.057, [](double x) {
    const double x2 = kCapPeak + kDecline / (2 * kCapCurv);
    if (x <= kCapPeak - kCapHalf) return kSlope * x;
    if (x <= x2) return 1.0 - kCapCurv * (x - kCapPeak) * (x - kCapPeak);
    return 1.0 - kCapCurv * (x2 - kCapPeak) * (x2 - kCapPeak) - kDecline * (x - x2);
  });
}

// The rule of breakage_mode.h: P(fail) = L(g m_fail), P(brittle | fail) = L(g m_brittle), L(z) = 1 / (1 + e^-z),
// with the gain g = 2. Each margin is the mean of its feature terms (f - threshold) / scale, each clamped
// to [-2, 2]; a margin whose terms all pass the clamp is +-2.
double L(double z) { return 1.0 / (1.0 + std::exp(-z)); }
constexpr double kGain = 2.0;

void ExpectProbabilities(double m_fail, double m_brittle, const BreakageClassification& c, double tol) {
  const double fail = L(kGain * m_fail), brittle = L(kGain * m_brittle);
  EXPECT_NEAR(fail * brittle, c.p_brittle, tol) << "P(brittle)";
  EXPECT_NEAR(fail * (1 - brittle), c.p_semi_brittle, tol) << "P(semi-brittle)";
  EXPECT_NEAR(1 - fail, c.p_ductile, tol) << "P(ductile)";
}

TEST(BreakageMode, StepDropFeaturesMatchTheConstruction) {
  const BreakageFeatures f = MeasureBreakageFeatures(StepDrop());
  // The +-h moving average (h = 0.0005) cuts the corner: the smoothed peak is the ramp at 0.02 - h.
  const double h = BreakageRule{}.smoothing_half_width, peak = 1.0 - kSlope * h;
  ExpectRelNear(peak * kMPa, f.peak_Pa, 1e-3, "smoothed peak");
  ExpectRelNear((peak - 0.2) / peak, f.steepest_drop, 5e-3, "step drop as a fraction of the peak");
  // A straight rise to a sharp peak: the 90 % band takes exactly 0.1 peak / slope.
  ExpectRelNear(1.0, f.peak_roundness, 0.02, "roundness of a linear rise");
  ExpectRelNear(1.0, f.secant_to_tangent, 0.02, "secant vs tangent of a linear rise");
  EXPECT_FALSE(f.peak_at_end);
  ASSERT_TRUE(f.fall_rate.has_value());
  EXPECT_GT(*f.fall_rate, 1.0) << "a step falls from 90 % to 60 % within the smoothing width";
}

TEST(BreakageMode, StepDropIsBrittle) {
  const BreakageClassification c = ClassifyBreakage(StepDrop());
  EXPECT_EQ(c.mode, BreakageMode::kBrittle);
  EXPECT_GT(c.p_brittle, 0.9);
  // Every term passes its clamp (features of StepDropFeaturesMatchTheConstruction): failure: drop 0.8
  // of the peak (threshold 0.10, scale 0.05), 90 % band ~0.0025 long (0.02, 0.005); brittleness: drop
  // (0.31, 0.05), roundness 1 (2.9, 0.6, lower is brittler), fall rate > 1 (0.30, 0.08). Both margins
  // are 2: P(brittle) = L(4)^2 = 0.9643, P(semi-brittle) = L(4) L(-4) = 0.0177, P(ductile) = L(-4) = 0.0180.
  EXPECT_DOUBLE_EQ(c.failure_margin, 2.0);
  EXPECT_DOUBLE_EQ(c.brittleness_margin, 2.0);
  ExpectProbabilities(2.0, 2.0, c, 1e-12);
  EXPECT_NEAR(0.9643, c.p_brittle, 1e-4);
}

TEST(BreakageMode, RoundPeakFeaturesMatchTheConstruction) {
  const BreakageFeatures f = MeasureBreakageFeatures(RoundPeak());
  // Hand values from the construction. Smoothing a parabola lowers it by c h^2 / 3 = 2e-4 of the peak,
  // well inside the 1-2 % tolerances.
  const double pre_band = std::sqrt(0.1 / kCapCurv);                   // 90 % crossing of the cap before xp
  const double post_band = (kDecline / (2 * kCapCurv)) + 0.025 / kDecline;  // 0.925 -> 0.9 on the decline
  ExpectRelNear(1.0 * kMPa, f.peak_Pa, 1e-3, "peak");
  ExpectRelNear(kCapPeak, f.peak_dLD, 0.01, "peak position");
  ExpectRelNear(pre_band / (0.1 / kSlope), f.peak_roundness, 0.02, "roundness sqrt(12)");
  ExpectRelNear(pre_band + post_band, f.plateau_length, 0.02, "90 % band width");
  ExpectRelNear(kDecline * 0.005, f.steepest_drop, 0.01, "steepest drop = decline slope x 0.005");
  ASSERT_TRUE(f.fall_rate.has_value());
  ExpectRelNear(kDecline * 0.005, *f.fall_rate, 0.01, "90-60 % fall rate on the straight decline");
  ExpectRelNear((1.0 / kCapPeak) / kSlope, f.secant_to_tangent, 0.01, "secant modulus at the peak / slope");
  ExpectRelNear(kCapCurv * 0.005 * 0.005, f.drop_after_peak, 0.02, "loss 0.005 after the peak, on the cap");
  // Areas: rise 0.5 x 0.014 x 0.7 + cap (0.012 - c d^3 / 3); after the peak the cap (0.006 - c 0.006^3 / 3)
  // and the decline 0.025 x (0.925 + 0.3) / 2.
  const double pre = 0.5 * 0.014 * 0.7 + 0.012 - kCapCurv * std::pow(0.012, 3) / 3;
  const double post = 0.006 - kCapCurv * std::pow(0.006, 3) / 3 + 0.025 * (0.925 + 0.3) / 2;
  ExpectRelNear(post / pre, f.energy_ratio, 1e-3, "post/pre energy ratio");
}

TEST(BreakageMode, RoundPeakWithGradualDeclineIsSemiBrittle) {
  const BreakageClassification c = ClassifyBreakage(RoundPeak());
  EXPECT_EQ(c.mode, BreakageMode::kSemiBrittle);
  EXPECT_GT(c.failure_margin, 0.0);
  EXPECT_LT(c.brittleness_margin, 0.0);
  // The margins from the hand features of RoundPeakFeaturesMatchTheConstruction (steepest drop and fall
  // rate 25 x 0.005 = 0.125, roundness sqrt(12) = 3.464, 90 % band sqrt(0.1 / c) + 25 / 2c + 0.001 =
  // 0.013928 with c = 50 / 0.024):
  //   m_fail = [(0.125 - 0.10) / 0.05 - (0.013928 - 0.02) / 0.005] / 2 = (0.5 + 1.2144) / 2 = 0.8572,
  //   m_brittle = [clamp((0.125 - 0.31) / 0.05) - (3.464 - 2.9) / 0.6 + clamp((0.125 - 0.30) / 0.08)] / 3
  //             = (-2 - 0.9402 - 2) / 3 = -1.6467.
  // The features hold to 1-2 %, which moves m_fail by up to 0.03 and m_brittle by 0.01.
  EXPECT_NEAR(0.8572, c.failure_margin, 0.03);
  EXPECT_NEAR(-1.6467, c.brittleness_margin, 0.01);
  // P(ductile) = L(-1.714) = 0.153, P(brittle) = L(1.714) L(-3.293) = 0.030; a margin error of 0.03 moves
  // a probability by at most g x 0.03 / 4 = 0.015.
  ExpectProbabilities(0.8572, -1.6467, c, 0.015);
}

TEST(BreakageMode, LongPlateauIsDuctile) {
  const Curve plateau = Sample(0.06, [](double x) { return std::min(kSlope * x, 1.0); });
  const BreakageClassification c = ClassifyBreakage(plateau);
  // The band starts where the ramp passes 0.9 MPa (0.018) and never ends.
  ExpectRelNear(0.06 - 0.9 / kSlope, c.features.plateau_length, 0.01, "plateau length");
  EXPECT_NEAR(c.features.steepest_drop, 0.0, 1e-9);
  EXPECT_EQ(c.mode, BreakageMode::kDuctile);
  EXPECT_GT(c.p_ductile, 0.9);
  // Both failure terms pass the clamp on the ductile side: no drop (0 against 0.10, scale 0.05) and a
  // band of 0.042 (0.02, 0.005); so does a record that still rises at its end, past 0.05: m_fail = -2,
  // P(ductile) = L(4) = 0.9820.
  EXPECT_DOUBLE_EQ(c.failure_margin, -2.0);
  EXPECT_NEAR(L(4.0), c.p_ductile, 1e-12);
}

TEST(BreakageMode, SaturatingRiseIsDuctileAndConclusiveOnlyWhenLong) {
  auto rise = [](double x) { return 1.0 - std::exp(-x / 0.02); };
  const BreakageClassification long_record = ClassifyBreakage(Sample(0.1, rise));
  EXPECT_TRUE(long_record.features.peak_at_end);
  EXPECT_EQ(long_record.mode, BreakageMode::kDuctile);
  EXPECT_TRUE(long_record.conclusive);
  // Still rising at dL/D 0.1, twice the conclusive record of 0.05: the full ductile margin, P = L(4).
  EXPECT_NEAR(L(4.0), long_record.p_ductile, 1e-12);
  // Stopped at dL/D 0.01, before any failure could show: a lean towards ductile, flagged.
  const BreakageClassification short_record = ClassifyBreakage(Sample(0.01, rise));
  EXPECT_FALSE(short_record.conclusive);
  EXPECT_LT(short_record.p_ductile, long_record.p_ductile);
}

TEST(BreakageMode, HandMadeFeaturesGiveTheMarginsAndProbabilitiesOfTheRule) {
  // Failure terms: drop (0.15 - 0.10) / 0.05 = 1, band -(0.015 - 0.02) / 0.005 = 1: m_fail = 1, which the
  // rule's comment puts at P(fail) = 0.88. Brittleness terms: drop (0.15 - 0.31) / 0.05 = -3.2, clamped
  // to -2, roundness -(2.9 - 2.9) / 0.6 = 0, no fall rate or energy jump: m_brittle = -1.
  // P(brittle) = L(2) L(-2) = 0.1050, P(semi-brittle) = L(2)^2 = 0.7758, P(ductile) = L(-2) = 0.1192.
  BreakageFeatures f;
  f.peak_Pa = 1e6;
  f.peak_dLD = 0.02;
  f.record_end_dLD = 0.06;
  f.steepest_drop = 0.15;
  f.plateau_length = 0.015;
  f.peak_roundness = 2.9;
  const BreakageClassification c = ClassifyBreakage(f);
  EXPECT_NEAR(1.0, c.failure_margin, 1e-12);
  EXPECT_NEAR(-1.0, c.brittleness_margin, 1e-12);
  EXPECT_NEAR(0.8808, 1.0 - c.p_ductile, 1e-4);
  EXPECT_NEAR(0.1050, c.p_brittle, 1e-4);
  EXPECT_NEAR(0.7758, c.p_semi_brittle, 1e-4);
  EXPECT_NEAR(0.1192, c.p_ductile, 1e-4);
  EXPECT_EQ(c.mode, BreakageMode::kSemiBrittle);
  // A fall rate of 0.46 adds a brittleness term (0.46 - 0.30) / 0.08 = 2: m_brittle = (-2 + 0 + 2) / 3 = 0,
  // an even split of the failed tablet: P(brittle) = P(semi-brittle) = L(2) / 2 = 0.4404.
  f.fall_rate = 0.46;
  const BreakageClassification even = ClassifyBreakage(f);
  EXPECT_NEAR(0.0, even.brittleness_margin, 1e-12);
  EXPECT_NEAR(0.4404, even.p_brittle, 1e-4);
  EXPECT_NEAR(0.4404, even.p_semi_brittle, 1e-4);
}

TEST(BreakageMode, KineticEnergyJumpOfAConstructedSeries) {
  // E_k grows as exp(50 dL/D) up to the peak and exp(150 dL/D) after it: the jump is (150 - 50) x 0.01 = 1.
  // Smoothing rounds the kink at the peak, which lowers the measured jump by ~2.5 %.
  const Curve curve = RoundPeak();
  SimulationExtras e;
  for (double x : curve.dLD)
    e.kinetic_energy_ratio.push_back(x <= kCapPeak ? std::exp(50 * x) : std::exp(50 * kCapPeak + 150 * (x - kCapPeak)));
  const BreakageFeatures f = MeasureBreakageFeatures(curve, e);
  ASSERT_TRUE(f.kinetic_energy_jump.has_value());
  ExpectRelNear(1.0, *f.kinetic_energy_jump, 0.035, "kinetic energy jump");
  EXPECT_FALSE(f.break_rate_peak.has_value());
}

TEST(BreakageMode, BreakRatePeakAndSharpnessOfAConstructedSeries) {
  // Rate 1 over dL/D 0.01-0.03 with an extra 5 over 0.020-0.022 (exactly the +-0.001 smoothing window):
  // peak 6; mean while breaking (0.02 x 1 + 0.002 x 5) / 0.02 = 1.5; sharpness 4. Tolerance 1.5 %: the
  // window's end rows fall in or out by rounding.
  const Curve curve = RoundPeak();
  SimulationExtras e;
  for (std::size_t k = 0; k < curve.dLD.size(); ++k)
    e.break_rate_norm.push_back((k >= 1000 && k <= 3000 ? 1.0 : 0.0) + (k >= 2000 && k <= 2200 ? 5.0 : 0.0));
  const BreakageFeatures f = MeasureBreakageFeatures(curve, e);
  ASSERT_TRUE(f.break_rate_peak && f.break_rate_sharpness);
  ExpectRelNear(6.0, *f.break_rate_peak, 0.015, "break rate peak");
  ExpectRelNear(4.0, *f.break_rate_sharpness, 0.015, "break rate sharpness");
}

TEST(BreakageMode, ExtrasOfTheWrongLengthAreRejected) {
  SimulationExtras e;
  e.kinetic_energy_ratio = {1.0, 2.0};
  EXPECT_THROW(MeasureBreakageFeatures(RoundPeak(), e), CurveError);
}

constexpr const char* kSimulatedHeader = "# simulated\ndLD,sigma1_MPa,bonds_broken,break_rate_norm,kinetic_energy_ratio\n";

TEST(BreakageModeReader, ReadsTheSimulationColumnsAlongTheCurve) {
  // Five hand-written rows, then rows to the reader's minimum: row k (from 6) has break rate k, E_k ratio 10 k.
  std::string rows;
  for (std::size_t k = 6; k <= kMinCurveRows; ++k)
    rows += std::to_string(0.001 * k) + ",0.05,7," + std::to_string(k) + "," + std::to_string(10 * k) + "\n";
  const std::string path = WriteScratchFile("ok.csv", std::string(kSimulatedHeader) +
                                                   "0.001,0.1,0,0,1.5\n# mid-file note\n0.002,0.2,1,1.9,2.5\n"
                                                   "0.003,0.3,3,3.8,4\n0.004,0.2,5,3.8,8\n0.005,0.1,6,1.9,9\n" + rows);
  std::vector<std::string> warnings;
  const std::vector<Curve> curves = ReadCurves(path, {}, warnings);  // the extra columns are ignored
  const SimulationExtras e = ReadSimulationExtras(path);
  ASSERT_EQ(curves.size(), 1u);
  ASSERT_EQ(e.break_rate_norm.size(), curves[0].dLD.size());
  ASSERT_EQ(e.kinetic_energy_ratio.size(), curves[0].dLD.size());
  EXPECT_DOUBLE_EQ(e.break_rate_norm[1], 1.9);
  EXPECT_DOUBLE_EQ(e.kinetic_energy_ratio[4], 9.0);
  EXPECT_DOUBLE_EQ(e.break_rate_norm[6], 7.0);
}

TEST(BreakageModeReader, ABadCellNamesFileLineAndColumn) {
  const std::string path =
      WriteScratchFile("bad.csv", std::string(kSimulatedHeader) + "0.001,0.1,0,0,1.5\n0.002,0.2,1,1.9,x2\n0.003,0.3,3,3.8,4\n");
  std::string message = "no error";
  try {
    ReadSimulationExtras(path);
  } catch (const CurveError& e) {
    message = e.what();
  }
  EXPECT_NE(message.find(path + ":4"), std::string::npos) << message;  // comment, header, row, bad row
  EXPECT_NE(message.find("kinetic_energy_ratio"), std::string::npos) << message;
  EXPECT_NE(message.find("x2"), std::string::npos) << message;
}

TEST(BreakageModeReader, LabCurveHasNoExtras) {
  const std::string path = WriteScratchFile("lab.csv", "dLD,sigma1_MPa\n0.001,0.1\n0.002,0.2\n");
  const SimulationExtras e = ReadSimulationExtras(path);
  EXPECT_TRUE(e.break_rate_norm.empty());
  EXPECT_TRUE(e.kinetic_energy_ratio.empty());
}

// A curve that only falls has its peak at the first point: no rise, so no steepest tangent (0/0). It is
// refused with the reason, never classified with NaN probabilities.
TEST(BreakageMode, APeakAtTheFirstPointIsRefusedNotNaN) {
  const Curve falling = Sample(0.04, [](double x) { return 1.0 - 10.0 * x; });
  try {
    const BreakageClassification c = ClassifyBreakage(falling);
    ADD_FAILURE() << "classified as " << ToString(c.mode) << " with P(brittle) " << c.p_brittle;
  } catch (const CurveError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("analytic: unclassifiable: the (smoothed) peak sigma_1"), std::string::npos) << m;
    EXPECT_NE(m.find("at the first point"), std::string::npos) << m;
  }
}

// Mean probabilities, worked by hand: (0.6 + 0.2) / 2, (0.3 + 0.7) / 2, (0.1 + 0.1) / 2.
TEST(BreakageModeEnsemble, CombinesTheMeanOfTheProbabilities) {
  BreakageClassification a, b;
  a.p_brittle = 0.6, a.p_semi_brittle = 0.3, a.p_ductile = 0.1;
  b.p_brittle = 0.2, b.p_semi_brittle = 0.7, b.p_ductile = 0.1;
  const EnsembleClassification e = CombineClassifications({a, b});
  EXPECT_DOUBLE_EQ(e.p_brittle, 0.4);
  EXPECT_DOUBLE_EQ(e.p_semi_brittle, 0.5);
  EXPECT_DOUBLE_EQ(e.p_ductile, 0.1);
  EXPECT_EQ(e.mode, BreakageMode::kSemiBrittle);
  EXPECT_EQ(e.curves, 2u);
  EXPECT_THROW(CombineClassifications({}), std::invalid_argument);
}

// A simulated curve shipped in data/twins/, classified with its simulation columns.
BreakageClassification ClassifyShipped(const std::string& name) {
  const std::string path = std::string(AGGLOFIT_SOURCE_DIR) + "/data/twins/" + name;
  std::vector<std::string> warnings;
  const std::vector<Curve> curves = ReadCurves(path, {}, warnings);
  EXPECT_EQ(curves.size(), 1u);
  const BreakageClassification c = ClassifyBreakage(curves.at(0), ReadSimulationExtras(path));
  EXPECT_TRUE(c.conclusive) << name;
  return c;
}

// The three simulated curves of the Fig. 11 parameter sets (data/twins/fig11): the labels are the paper's.
TEST(BreakageModeTwins, Fig11CurvesHaveThePapersModes) {
  EXPECT_EQ(ClassifyShipped("fig11/brittle.csv").mode, BreakageMode::kBrittle);
  EXPECT_EQ(ClassifyShipped("fig11/semi_brittle.csv").mode, BreakageMode::kSemiBrittle);
  EXPECT_EQ(ClassifyShipped("fig11/ductile.csv").mode, BreakageMode::kDuctile);
}

// The Fig. 11 parameter sets on three packings of the current protocol at 10,000 particles
// (data/twins/fig11_N10000): each set, classified over its three tablets, gets the paper's label.
TEST(BreakageModeTwins, Fig11SetsOverThreePackingsHaveThePapersModes) {
  const std::pair<const char*, BreakageMode> sets[] = {{"brittle", BreakageMode::kBrittle},
                                                       {"semi_brittle", BreakageMode::kSemiBrittle},
                                                       {"ductile", BreakageMode::kDuctile}};
  for (const auto& [set, mode] : sets) {
    std::vector<BreakageClassification> each;
    for (int k = 1; k <= 3; ++k)
      each.push_back(ClassifyShipped("fig11_N10000/" + std::string(set) + "/replicate_" + std::to_string(k) + ".csv"));
    const EnsembleClassification e = CombineClassifications(each);
    EXPECT_EQ(e.mode, mode) << set << ": P(brittle) " << e.p_brittle << ", P(semi-brittle) " << e.p_semi_brittle
                            << ", P(ductile) " << e.p_ductile;
  }
}

}  // namespace
}  // namespace agglofit::testing
