// Bond formation (Simulation::FormBonds): which pairs get a bond, and each bond's stiffness and radius,
// on a few spheres whose overlaps are set by hand.
#include <stdexcept>

#include "test_util.h"

namespace agglofit::testing {
namespace {

constexpr double kR0 = 10e-6, kR1 = 20e-6, kR2 = 15e-6, kR3 = 12e-6;  // [m]
constexpr double kD01 = 1e-6, kD12 = 2e-6;                            // overlaps [m]

// Four spheres at rest on the x axis, no gravity: 0-1 overlap by 1 um, 1-2 by 2 um; 2-3 are 1 um apart
// (no bond), and 0-2 are far apart. The mean radius is (10 + 20 + 15 + 12) / 4 = 14.25 um.
Simulation Chain(const nlohmann::json& bond) {
  State s;
  const double x1 = kR0 + kR1 - kD01, x2 = x1 + kR1 + kR2 - kD12, x3 = x2 + kR2 + kR3 + 1e-6;
  s.particles.Add(Vec3(0, 0, 0), kR0, 1540.0 * 1e6, 10);
  s.particles.Add(Vec3(x1, 0, 0), kR1, 1540.0 * 1e6, 11);
  s.particles.Add(Vec3(x2, 0, 0), kR2, 1540.0 * 1e6, 12);
  s.particles.Add(Vec3(x3, 0, 0), kR3, 1540.0 * 1e6, 13);
  return Simulation(ModelFrom({{"gravity_m_s2", 0.0}, {"bond", bond}}), std::move(s));
}

// The bond between particle ids a and b, or a failure.
const ParallelBondState* BondOf(const Simulation& sim, std::int64_t a, std::int64_t b) {
  const State& s = sim.state();
  for (std::size_t k = 0; k < s.bonds.size(); ++k) {
    const std::int64_t i = s.particles.id[s.bonds.first[k]], j = s.particles.id[s.bonds.second[k]];
    if ((i == a && j == b) || (i == b && j == a)) return &s.bonds.state[k];
  }
  ADD_FAILURE() << "no bond between " << a << " and " << b;
  return nullptr;
}

TEST(FormBonds, StiffnessIsEbOverTheSumOfRadiiAndTheMeanOverlapRadiusIsEq13) {
  // The default shear ratio, k_t^b / k_n^b = 1 / (2 (1 + nu)) at nu = 0.25: 0.4.
  Simulation sim = Chain({{"E_b_Pa", 300e6}});
  const BondFormation f = sim.FormBonds();
  // Two overlapping pairs; 2-3 do not touch.
  ASSERT_EQ(f.bonds, 2u);
  ASSERT_EQ(sim.state().bonds.size(), 2u);
  ExpectRelNear(0.5 * (kD01 + kD12), f.mean_overlap, 1e-9, "mean overlap (1 + 2) / 2 um");
  // Eq. 13: pi rb^2 = pi r_mean delta_mean, rb = sqrt(14.25 um x 1.5 um) = 4.6232 um.
  const double rb = std::sqrt(14.25e-6 * 1.5e-6);
  ExpectRelNear(4.6232e-6, rb, 1e-4, "hand value of rb");
  ExpectRelNear(rb, f.radius, 1e-9, "bond radius");
  const ParallelBondState* b01 = BondOf(sim, 10, 11);
  const ParallelBondState* b12 = BondOf(sim, 11, 12);
  ASSERT_TRUE(b01 && b12);
  // Eq. 10: k_n^b = E_b / (r_i + r_j): 300 MPa / 30 um = 1e13 Pa/m; 300 MPa / 35 um = 8.5714e12 Pa/m.
  ExpectRelNear(1e13, b01->kn_b, 1e-12, "k_n^b of the 10 + 20 um pair");
  ExpectRelNear(300e6 / 35e-6, b12->kn_b, 1e-12, "k_n^b of the 20 + 15 um pair");
  ExpectRelNear(0.4e13, b01->kt_b, 1e-12, "k_t^b = 0.4 k_n^b");
  ExpectRelNear(0.4 * 300e6 / 35e-6, b12->kt_b, 1e-12, "k_t^b = 0.4 k_n^b");
  ExpectRelNear(rb, b01->rb, 1e-9, "one rb for every bond (mean-overlap rule)");
  ExpectRelNear(rb, b12->rb, 1e-9, "one rb for every bond (mean-overlap rule)");
  // A new bond carries no load.
  EXPECT_EQ(b01->fn, 0.0);
  EXPECT_EQ(b01->ft.norm(), 0.0);
  EXPECT_THROW(sim.FormBonds(), std::logic_error) << "bonds form once";
}

TEST(FormBonds, ShearStiffnessFollowsThePoissonRatio) {
  Simulation sim = Chain({{"E_b_Pa", 300e6}, {"poisson_ratio", 0.3}});
  ASSERT_EQ(sim.FormBonds().bonds, 2u);
  // 1 / (2 x 1.3) = 0.384615 of 1e13 Pa/m.
  ExpectRelNear(3.84615e12, BondOf(sim, 10, 11)->kt_b, 1e-5, "k_t^b at nu = 0.3");
}

TEST(FormBonds, LocalRuleGivesEachBondTheRadiusOfItsOwnOverlap) {
  Simulation sim = Chain({{"radius_rule", "local"}});
  ASSERT_EQ(sim.FormBonds().bonds, 2u);
  // rb^2 = r* delta: r* = 10 x 20 / 30 = 6.667 um, delta 1 um; r* = 20 x 15 / 35 = 8.571 um, delta 2 um.
  ExpectRelNear(std::sqrt(20e-6 / 3.0 * 1e-6), BondOf(sim, 10, 11)->rb, 1e-9, "rb of the 10 + 20 um pair");
  ExpectRelNear(std::sqrt(60e-6 / 7.0 * 2e-6), BondOf(sim, 11, 12)->rb, 1e-9, "rb of the 20 + 15 um pair");
}

TEST(FormBonds, FixedRuleGivesEveryBondTheGivenRadius) {
  Simulation sim = Chain({{"radius_rule", "fixed"}, {"radius_m", 3e-6}});
  const BondFormation f = sim.FormBonds();
  ASSERT_EQ(f.bonds, 2u);
  EXPECT_EQ(f.radius, 3e-6);
  EXPECT_EQ(BondOf(sim, 10, 11)->rb, 3e-6);
  EXPECT_EQ(BondOf(sim, 11, 12)->rb, 3e-6);
}

TEST(FormBonds, AContactRadiusAboveOneBondsNeighboursAGapApart) {
  // 2 and 3 (15 + 12 um) are 1 um apart. A contact radius factor lambda bonds a pair closer than
  // lambda (ri + rj): 1.04 reaches 27 x 0.04 = 1.08 um, 1.03 only 0.81 um; 0 and 2 (62 um apart
  // against 25 um) stay unbonded at either.
  Simulation near = Chain({{"contact_radius_factor", 1.03}});
  EXPECT_EQ(near.FormBonds().bonds, 2u) << "a 1 um gap is beyond 0.81 um";
  Simulation wide = Chain({{"contact_radius_factor", 1.04}});
  const BondFormation f = wide.FormBonds();
  ASSERT_EQ(f.bonds, 3u) << "a 1 um gap is within 1.08 um";
  ASSERT_TRUE(BondOf(wide, 12, 13));
  // The pair across the gap has no overlap: the mean is (1 + 2 + 0) / 3 = 1 um, and Eq. 13 gives
  // rb = sqrt(14.25 um x 1 um) to every bond.
  ExpectRelNear(1e-6, f.mean_overlap, 1e-9, "mean overlap with the gap pair counted as 0");
  ExpectRelNear(std::sqrt(14.25e-6 * 1e-6), BondOf(wide, 12, 13)->rb, 1e-9, "rb of the bond across the gap");
  ExpectRelNear(220e6 / 27e-6, BondOf(wide, 12, 13)->kn_b, 1e-12, "Eq. 10 with the default E_b");
}

TEST(FormBonds, ABondAcrossAGapCarriesTheTensionOfEq9AsThePairSeparates) {
  // A 15 and a 12 um sphere 1 um apart, bonded at lambda = 1.04 with a fixed rb = 3 um, separate at
  // v. The bond (Eq. 9) is a spring k = kn_b A from zero load, kn_b = E_b / (ri + rj) (Eq. 10):
  // 220 MPa / 27 um x pi (3 um)^2 = 230 N/m; the pair oscillates on it at omega = sqrt(k / m*), so
  // after t its tension is k v sin(omega t) / omega (omega t = 0.34 after 20 steps of 3 us).
  const double v = 2e-5, dt = 3e-6, rb = 3e-6;
  Simulation sim(ModelFrom({{"gravity_m_s2", 0.0}, {"time_step_s", dt},
                            {"bond", {{"contact_radius_factor", 1.04}, {"radius_rule", "fixed"}, {"radius_m", rb}}}}),
                 TwoSpheres(15e-6, 12e-6, 28e-6, Vec3(-0.5 * v, 0, 0), Vec3(0.5 * v, 0, 0)));
  ASSERT_EQ(sim.FormBonds().bonds, 1u) << "the pair 1 um apart bonds";
  ASSERT_TRUE(sim.Run(20).ok());
  const double k = 220e6 / 27e-6 * kPi * rb * rb;
  const double m1 = SphereMass(15e-6), m2 = SphereMass(12e-6);
  const double omega = std::sqrt(k * (m1 + m2) / (m1 * m2)), t = 20 * dt;
  ExpectRelNear(k * v * std::sin(omega * t) / omega, -sim.state().bonds.state[0].fn, 1e-3, "bond tension after 20 steps");
}

TEST(FormBonds, TheLocalRuleRefusesAContactRadiusAboveOne) {
  // rb^2 = r* delta would give the bond across a gap no cross-section.
  EXPECT_THROW(Chain({{"radius_rule", "local"}, {"contact_radius_factor", 1.02}}), ConfigError);
}

}  // namespace
}  // namespace agglofit::testing
