// compaction_dependent_strength (protocol/src/effects/compaction_dependent_strength.cpp): one factor per
// tablet, the power law of its mean overlap, and its limits.
#include <cmath>
#include <numeric>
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
  return StrengthHooks("compaction_dependent_strength", alpha, f_ref);
}

// The strengths a bond gets from 12 MPa (tensile) and 20 MPa (shear) in a tablet of the given mean
// overlap and mean radius.
std::pair<double, double> Strengths(const engine::BondHooks& h, double r_i, double r_j, double overlap,
                                    double mean_overlap, double mean_radius) {
  return StrengthsAt(h, {3, 4, r_i, r_j, overlap, 99, mean_overlap, mean_radius});
}

// The factor is (delta_mean / (f_ref r_mean))^alpha: the scenario's strengths at the reference, the
// ratio of two tablets' strengths their overlap ratio to the exponent, and the pair's own overlap and
// radii play no part.
TEST(CompactionDependentStrength, EveryBondOfATabletGetsTheFactorOfItsMeanOverlap) {
  const double r_mean = 20e-6;
  for (double alpha : {0.5, 1.0, 2.5}) {
    const auto h = Hooks(alpha, 0.175);
    const auto [s_ref, t_ref] = Strengths(*h, 10e-6, 30e-6, 1e-6, 0.175 * r_mean, r_mean);
    ExpectRelNear(12e6, s_ref, 1e-12, "sigma_c at the reference compaction");
    ExpectRelNear(20e6, t_ref, 1e-12, "tau_c at the reference compaction");
    const auto [s_loose, t_loose] = Strengths(*h, 10e-6, 30e-6, 1e-6, 0.078 * r_mean, r_mean);
    ExpectRelNear(std::pow(0.078 / 0.175, alpha), s_loose / 12e6, 1e-12, "sigma_c factor at alpha = " + std::to_string(alpha));
    ExpectRelNear(std::pow(0.078 / 0.175, alpha), t_loose / 20e6, 1e-12, "tau_c factor at alpha = " + std::to_string(alpha));
    for (double own : {1e-9, 3e-6, 9e-6}) {
      const auto [s, t] = Strengths(*h, 12e-6, 25e-6, own, 0.078 * r_mean, r_mean);
      EXPECT_EQ(s_loose, s) << "a bond of overlap " << own << " m";
      EXPECT_EQ(t_loose, t);
    }
  }
  const auto [s0, t0] = Strengths(*Hooks(0.0, 0.175), 10e-6, 30e-6, 1e-6, 0.01 * r_mean, r_mean);
  EXPECT_EQ(12e6, s0) << "alpha = 0 is the paper's constant strength";
  EXPECT_EQ(20e6, t0);
}

// On the shared relaxed tablet (38 MPa): the factor comes from the tablet's own mean overlap and mean
// radius, computed here from the positions the bonds form at; looser than the 153 MPa reference, so
// every bond is weaker by the same factor.
TEST(CompactionDependentStrength, TheSharedTabletsBondsAllGetTheFactorOfItsOwnCompaction) {
  const double alpha = 1.5;
  const State s = SharedTabletBonded({{"compaction_dependent_strength", {{"exponent", alpha}}}});
  const Bonds& b = s.bonds;
  const Particles& p = s.particles;
  ASSERT_GT(b.size(), 100u);
  double overlap_sum = 0.0, radius_sum = 0.0;
  for (std::size_t k = 0; k < b.size(); ++k)
    overlap_sum += p.r(b.first[k]) + p.r(b.second[k]) - (p.x(b.second[k]) - p.x(b.first[k])).norm();
  for (std::size_t i = 0; i < p.size(); ++i) radius_sum += p.r(i);
  const double x = (overlap_sum / static_cast<double>(b.size())) / (radius_sum / static_cast<double>(p.size()));
  ASSERT_LT(x, 0.175) << "the 38 MPa tablet should be looser than the 153 MPa reference";
  const double expected = 12e6 * std::pow(x / 0.175, alpha);
  for (std::size_t k = 0; k < b.size(); ++k) {
    ExpectRelNear(expected, b.state[k].sigma_c, 1e-9, "sigma_c of bond " + std::to_string(k));
    ExpectRelNear(expected, b.state[k].tau_c, 1e-9, "tau_c (= sigma_c by default) of bond " + std::to_string(k));
  }
}

}  // namespace
}  // namespace agglofit::testing
