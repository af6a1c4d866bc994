// pressure_dependent_strength (protocol/src/effects/pressure_dependent_strength.cpp): the power law of
// the overlap, its limits, and a tablet's bonds each with the factor of its own overlap.
#include <cmath>
#include <vector>

#include "agglofit/protocol/effects/effect.h"
#include "agglofit/protocol/protocol.h"
#include "fixtures/shared_tablets.h"
#include "protocol/effects/strength_hooks.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::protocol;

std::shared_ptr<const engine::BondHooks> Hooks(double alpha, double f_ref) {
  return StrengthHooks("pressure_dependent_strength", alpha, f_ref);
}

// The strengths a bond of the given pair and overlap gets from 12 MPa (tensile) and 20 MPa (shear).
std::pair<double, double> Strengths(const engine::BondHooks& h, double r_i, double r_j, double overlap) {
  return StrengthsAt(h, {3, 4, r_i, r_j, overlap, 99});
}

// Between two overlaps of one pair the strengths differ by (d1 / d2)^alpha; at delta = f_ref r* they are
// the scenario's; r* = ri rj / (ri + rj) sets the scale (a 10 um and a 30 um sphere: r* = 7.5 um).
TEST(PressureDependentStrength, TheStrengthRatioOfTwoOverlapsIsTheirRatioToTheExponent) {
  for (double alpha : {0.5, 1.0, 2.5}) {
    const auto h = Hooks(alpha, 0.3);
    const auto [s1, t1] = Strengths(*h, 10e-6, 30e-6, 3e-6);
    const auto [s2, t2] = Strengths(*h, 10e-6, 30e-6, 0.75e-6);
    ExpectRelNear(std::pow(4.0, alpha), s1 / s2, 1e-12, "sigma_c ratio at alpha = " + std::to_string(alpha));
    ExpectRelNear(std::pow(4.0, alpha), t1 / t2, 1e-12, "tau_c ratio at alpha = " + std::to_string(alpha));
    const auto [s_ref, t_ref] = Strengths(*h, 10e-6, 30e-6, 0.3 * 7.5e-6);
    ExpectRelNear(12e6, s_ref, 1e-12, "sigma_c at the reference overlap");
    ExpectRelNear(20e6, t_ref, 1e-12, "tau_c at the reference overlap");
    ExpectRelNear(12e6 * std::pow(3e-6 / (0.3 * 7.5e-6), alpha), s1, 1e-12, "sigma_c of a deep contact");
  }
}

TEST(PressureDependentStrength, ZeroExponentIsThePapersConstantStrengthBitForBit) {
  const auto h = Hooks(0.0, 0.3);
  for (double overlap : {1e-9, 0.3e-6, 2e-6, 9e-6}) {
    const auto [s, t] = Strengths(*h, 12e-6, 25e-6, overlap);
    EXPECT_EQ(12e6, s);
    EXPECT_EQ(20e6, t);
  }
}

// On the shared relaxed tablet (38 MPa): each bond's strength is the factor of its own pair's overlap,
// computed here from the positions the bonds form at; the tablet is looser than the 153 MPa tablet whose
// mean overlap fraction is the default reference, so at alpha = 1 its bonds are weaker on the mean.
TEST(PressureDependentStrength, EachBondOfATabletGetsTheFactorOfItsOwnOverlap) {
  const EffectSpec* spec = FindEffect("pressure_dependent_strength");
  double f_ref = 0.0;
  for (const EffectParameter& p : spec->parameters)
    if (p.key == "reference_overlap_fraction") f_ref = p.default_value;
  ASSERT_GT(f_ref, 0.0);
  for (double alpha : {1.0, 1.5}) {
    const State s = SharedTabletBonded({{"pressure_dependent_strength", {{"exponent", alpha}}}});
    const Bonds& b = s.bonds;
    const Particles& p = s.particles;
    ASSERT_GT(b.size(), 100u);
    double mean = 0.0;
    for (std::size_t k = 0; k < b.size(); ++k) {
      const std::size_t i = b.first[k], jj = b.second[k];
      ASSERT_EQ(13, b.image[k]) << "the tablet is not periodic";
      const double ri = p.r(i), rj = p.r(jj);
      const double overlap = ri + rj - (p.x(jj) - p.x(i)).norm();
      const double expected = 12e6 * std::pow(overlap / (f_ref * ri * rj / (ri + rj)), alpha);
      ExpectRelNear(expected, b.state[k].sigma_c, 1e-9, "sigma_c of bond " + std::to_string(k));
      ExpectRelNear(expected, b.state[k].tau_c, 1e-9, "tau_c of bond " + std::to_string(k));
      mean += b.state[k].sigma_c / 12e6 / b.size();
    }
    if (alpha == 1.0) {
      EXPECT_LT(mean, 1.0) << "a 38 MPa tablet's bonds should be weaker than at the 153 MPa reference";
    }
  }
}

}  // namespace
}  // namespace agglofit::testing
