// The parallel bond (paper Eq. 9-11) under prescribed relative motion.
#include "agglofit/engine/laws/parallel_bond.h"

#include <random>

#include "test_util.h"

namespace agglofit::testing {
namespace {

constexpr double kRi = 20e-6, kRj = 30e-6, kDt = 1e-7;
constexpr double kEb = 220e6, kRb = 8e-6;

ParallelBondState NewBond() {
  ParallelBondState b;
  b.rb = kRb;
  b.kn_b = kEb / (kRi + kRj);  // Eq. (10)
  b.kt_b = 0.4 * b.kn_b;
  return b;
}

// Steps the bond with a constant relative velocity and spin; returns the step at which it broke (or -1).
int Drive(ParallelBondState& b, const ParallelBondStrength& s, const Vec3& v, const Vec3& w, int steps,
          BondBreak* mode = nullptr) {
  for (int k = 0; k < steps; ++k) {
    ContactResult out;
    const BondBreak brk = UpdateParallelBond(s, Vec3::UnitX(), v, w, kRi, kRj, kDt, b, out);
    if (brk != BondBreak::kNone) {
      if (mode) *mode = brk;
      return k;
    }
  }
  return -1;
}

TEST(ParallelBond, AxialStiffnessIsEbAOverSumOfRadii) {
  // Stretching by u gives a tensile force E_b A u / (ri + rj).
  ParallelBondState b = NewBond();
  const ParallelBondStrength strong{1e12, 1e12};
  Drive(b, strong, Vec3(1e-3, 0, 0), Vec3::Zero(), 1000);  // u = 1e-3 * 1e-7 * 1000 = 1e-7 m
  const double area = kPi * kRb * kRb;
  ExpectRelNear(-kEb * area / (kRi + kRj) * 1e-7, b.fn, 1e-9, "normal bond force after 0.1 um of stretch");
}

TEST(ParallelBond, BreaksInTensionWhenTheTensileStressExceedsSigmaC) {
  // Pure stretch: sigma_max = -F_n / A = E_b u / (ri + rj). With sigma_c = 12 MPa the bond must
  // break on the first step where u exceeds 12e6 * 50e-6 / 220e6 = 2.7273 um (1e-10 m per step).
  ParallelBondState b = NewBond();
  BondBreak mode = BondBreak::kNone;
  const int k = Drive(b, {12e6, 1e12}, Vec3(1e-3, 0, 0), Vec3::Zero(), 100000, &mode);
  const double u_break = 12e6 * (kRi + kRj) / kEb;
  EXPECT_EQ(BondBreak::kTension, mode);
  EXPECT_EQ(static_cast<int>(std::floor(u_break / 1e-10)), k) << "break step";
  // The stored force at the break is sigma_c A to within one step's increment.
  const double area = kPi * kRb * kRb;
  ExpectRelNear(12e6 * area, -b.fn, 1e-4, "tensile force at the break");
}

TEST(ParallelBond, CompressionNeverBreaksInTension) {
  ParallelBondState b = NewBond();
  EXPECT_EQ(-1, Drive(b, {12e6, 1e12}, Vec3(-1e-3, 0, 0), Vec3::Zero(), 20000));
  EXPECT_GT(b.fn, 0.0) << "compression is positive";
}

TEST(ParallelBond, BreaksInShearAtTauC) {
  // Pure sliding: tau_max = |F_t| / A = kt_b u_t with kt_b = 0.4 E_b / (ri + rj); tau_c = 5 MPa is
  // reached at u_t = 5e6 / (0.4 * 220e6 / 50e-6) = 2.8409 um.
  ParallelBondState b = NewBond();
  BondBreak mode = BondBreak::kNone;
  const int k = Drive(b, {1e12, 5e6}, Vec3(0, 1e-3, 0), Vec3::Zero(), 100000, &mode);
  EXPECT_EQ(BondBreak::kShear, mode);
  const double u_break = 5e6 / (0.4 * kEb / (kRi + kRj));
  EXPECT_EQ(static_cast<int>(std::floor(u_break / 1e-10)), k) << "break step";
}

TEST(ParallelBond, BendingMomentUnderPrescribedRelativeRotation) {
  // A relative rotation theta about y (normal x) bends the bond: |M_t| = kn_b (J/2) theta, and the
  // tensile stress 2 |M_t| rb / J = kn_b rb theta.
  ParallelBondState b = NewBond();
  const double theta = 1e-3;
  Drive(b, {1e12, 1e12}, Vec3::Zero(), Vec3(0, theta / (1000 * kDt), 0), 1000);
  const double j = kPi * std::pow(kRb, 4) / 2.0;
  ExpectRelNear(b.kn_b * j / 2.0 * theta, b.mt.norm(), 1e-9, "bending moment");
  EXPECT_LT(b.mt.y(), 0.0) << "the moment on j opposes its rotation relative to i";
  ExpectRelNear(b.kn_b * kRb * theta, ParallelBondStresses(b).sigma_max, 1e-9, "bending stress");
}

TEST(ParallelBond, TwistingMomentUnderRelativeSpinAboutTheNormal) {
  ParallelBondState b = NewBond();
  const double theta = 2e-3;
  Drive(b, {1e12, 1e12}, Vec3::Zero(), Vec3(theta / (1000 * kDt), 0, 0), 1000);
  const double j = kPi * std::pow(kRb, 4) / 2.0;
  ExpectRelNear(-b.kt_b * j * theta, b.mn, 1e-9, "twisting moment kt_b J theta");
}

TEST(ParallelBond, TheBreakTestIsEq11OnTheStresses) {
  // ParallelBondBreak rearranges Eq. (11) to avoid roots and divisions; on random loads around the
  // strengths (tension and compression, shear, twist and bending mixed) it must decide as the
  // stresses themselves do, tension first. States within 1e-9 of a threshold are left out (rounding).
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const ParallelBondStrength s{12e6, 9e6};
  int tension = 0, shear = 0, intact = 0;
  for (int n = 0; n < 20000; ++n) {
    ParallelBondState b = NewBond();
    const double a = b.Area(), j = b.PolarMoment();
    b.fn = 1.5 * s.sigma_c * a * u(rng);
    b.ft = Vec3(0, u(rng), u(rng)) * (s.tau_c * a);
    b.mn = 0.5 * s.tau_c * j / kRb * u(rng);
    b.mt = Vec3(0, u(rng), u(rng)) * (0.5 * s.sigma_c * j / kRb);
    const BondStress st = ParallelBondStresses(b);
    if (std::abs(st.sigma_max / s.sigma_c - 1.0) < 1e-9 || std::abs(st.tau_max / s.tau_c - 1.0) < 1e-9) continue;
    const BondBreak want = st.sigma_max > s.sigma_c ? BondBreak::kTension
                           : st.tau_max > s.tau_c   ? BondBreak::kShear
                                                    : BondBreak::kNone;
    ASSERT_EQ(want, ParallelBondBreak(s, b)) << "sigma_max " << st.sigma_max << ", tau_max " << st.tau_max;
    (want == BondBreak::kTension ? tension : want == BondBreak::kShear ? shear : intact) += 1;
  }
  // Every outcome was met often enough for the comparison to mean something.
  EXPECT_GT(tension, 2000);
  EXPECT_GT(shear, 2000);
  EXPECT_GT(intact, 2000);
}

}  // namespace
}  // namespace agglofit::testing
