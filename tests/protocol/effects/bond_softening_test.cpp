// bond_softening (protocol/src/effects/bond_softening.cpp): the force-opening law of one bond pulled
// apart against its closed form (linear rise, linear softening, fracture energy, break), unloading
// and reloading, and the damage carried through a checkpoint.
#include <cmath>
#include <filesystem>
#include <vector>

#include "agglofit/engine/checkpoint.h"
#include "agglofit/protocol/effects/effect.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::protocol;

constexpr double kR = 20e-6, kRb = 5e-6, kEb = 220e6, kSigmaC = 12e6;
constexpr double kKn = kEb / (2.0 * kR);               // kn_b [Pa/m], Eq. 10
constexpr double kArea = kPi * kRb * kRb;              // [m^2]
constexpr double kFc = kSigmaC * kArea;                // tensile capacity [N]
constexpr double kUp = kSigmaC / kKn;                  // opening at the strength [m]
constexpr double kSpeed = 1e-3;                        // opening speed [m/s]
constexpr double kDu = kSpeed * 3e-6;                  // opening per step at the default time step [m]

// A model with a fixed bond radius and, if ratio > 0, the softening effect.
Model SofteningModel(double ratio) {
  Model m = ModelFrom({{"bond", {{"radius_rule", "fixed"}, {"radius_m", kRb}, {"E_b_Pa", kEb}, {"sigma_c_Pa", kSigmaC}}}});
  m.gravity = Vec3::Zero();
  if (ratio > 0.0) m.bond.hooks.push_back(FindEffect("bond_softening")->make({{{"softening_ratio", ratio}}})->BondHooks());
  return m;
}

// Two equal spheres overlapping by 0.1 um, so heavy (density 1e20 kg/m^3) that the loads do not change
// their velocities: the pair opens at the imposed speed, as under displacement control.
State HeavyPair() {
  State s;
  s.particles.Add(Vec3(0, 0, 0), kR, 1e20, 1);
  s.particles.Add(Vec3(2.0 * kR - 0.1e-6, 0, 0), kR, 1e20, 2);
  return s;
}

void SetOpeningSpeed(Simulation& sim, double v) {
  sim.mutable_state().particles.v(0) = Vec3(-0.5 * v, 0, 0);
  sim.mutable_state().particles.v(1) = Vec3(0.5 * v, 0, 0);
}

double Gap(const Simulation& sim) { return sim.state().particles.x(1).x() - sim.state().particles.x(0).x(); }

// The tension the bond carries (its stored normal force, > 0 in tension), or -1 once broken.
double Tension(const Simulation& sim) {
  return sim.state().bonds.intact[0] ? -sim.state().bonds.state[0].fn : -1.0;
}

// The closed form of a monotonic opening u: kn A u up to F_c, then linear to zero over R u_p.
double Expected(double u, double ratio) {
  if (u <= kUp) return kKn * kArea * u;
  return kFc * (1.0 - (u - kUp) / (ratio * kUp));
}

struct Pull {
  std::vector<double> u, force;  // per step while intact
  double u_break = -1.0;         // opening at the step the bond broke
};

Pull PullApart(double ratio, int max_steps) {
  Simulation sim(SofteningModel(ratio), HeavyPair());
  SetOpeningSpeed(sim, kSpeed);
  sim.FormBonds();
  const double gap0 = Gap(sim);
  Pull out;
  for (int k = 0; k < max_steps; ++k) {
    const StepStatus st = sim.Step();
    EXPECT_TRUE(st.ok()) << st.message;
    const double u = Gap(sim) - gap0, f = Tension(sim);
    if (f < 0.0) {
      out.u_break = u;
      break;
    }
    out.u.push_back(u);
    out.force.push_back(f);
  }
  return out;
}

// The force follows the closed form step by step, the area under it is the fracture energy
// F_c u_p (1 + R) / 2, and the bond breaks when the opening reaches u_p (1 + R).
TEST(BondSoftening, APulledBondRisesToItsStrengthThenSoftensLinearlyToZeroAndBreaks) {
  for (double ratio : {0.5, 3.0}) {
    const Pull p = PullApart(ratio, static_cast<int>(3.0 * (1.0 + ratio) * kUp / kDu));
    ASSERT_GT(p.u_break, 0.0) << "the bond must break once fully softened (R = " << ratio << ")";
    double peak = 0.0;
    for (std::size_t k = 0; k < p.u.size(); ++k) {
      // Loose by 1e-6 F_c: the opening is integrated from the velocities in both (rounding only).
      ASSERT_NEAR(Expected(p.u[k], ratio), p.force[k], 1e-6 * kFc) << "opening " << p.u[k] << " m, R = " << ratio;
      peak = std::max(peak, p.force[k]);
    }
    ExpectRelNear(kFc, peak, kDu / kUp, "peak force at R = " + std::to_string(ratio));
    EXPECT_NEAR((1.0 + ratio) * kUp, p.u_break, 1.01 * kDu) << "R = " << ratio;
    // Trapezoids up to the break, where the force is zero; the kink at the peak costs O(du / u_p).
    double energy = 0.0, u_prev = 0.0, f_prev = 0.0;
    for (std::size_t k = 0; k <= p.u.size(); ++k) {
      const double u = k < p.u.size() ? p.u[k] : p.u_break, f = k < p.u.size() ? p.force[k] : 0.0;
      energy += 0.5 * (f + f_prev) * (u - u_prev);
      u_prev = u, f_prev = f;
    }
    ExpectRelNear(0.5 * kFc * kUp * (1.0 + ratio), energy, 2e-3, "fracture energy at R = " + std::to_string(ratio));
  }
}

// Without the effect the bond breaks at the strength; a tiny ratio is that sudden loss in the limit.
TEST(BondSoftening, ATinyRatioIsThePapersSuddenLoss) {
  const Pull plain = PullApart(0.0, 2000), tiny = PullApart(0.01, 2000);
  EXPECT_NEAR(kUp, plain.u_break, 1.01 * kDu);
  EXPECT_NEAR(1.01 * kUp, tiny.u_break, 1.01 * kDu);
}

// Opened half way down the softening line (capacity F_c / 2), closed by u_p / 4 and opened again: it
// unloads and reloads along the intact stiffness kn A, meets the softening line where it left it, and
// follows it to zero.
TEST(BondSoftening, UnloadingAndReloadingFollowTheIntactStiffnessUpToTheSoftenedCapacity) {
  const double ratio = 2.0, u_turn = kUp * (1.0 + 0.5 * ratio), back = 0.25 * kUp;
  Simulation sim(SofteningModel(ratio), HeavyPair());
  SetOpeningSpeed(sim, kSpeed);
  sim.FormBonds();
  const double gap0 = Gap(sim);
  auto step = [&] {
    const StepStatus st = sim.Step();
    EXPECT_TRUE(st.ok()) << st.message;
    return Gap(sim) - gap0;
  };
  double u = 0.0;
  while (u < u_turn) u = step();
  const double u_rev = u, f_rev = Expected(u_rev, ratio);
  ASSERT_NEAR(f_rev, Tension(sim), 1e-6 * kFc);
  SetOpeningSpeed(sim, -kSpeed);
  while (u > u_rev - back) {
    u = step();
    ASSERT_NEAR(f_rev - kKn * kArea * (u_rev - u), Tension(sim), 1e-6 * kFc) << "unloading at " << u;
  }
  SetOpeningSpeed(sim, kSpeed);
  double u_break = -1.0;
  for (int k = 0; k < 10000 && u_break < 0.0; ++k) {
    u = step();
    const double f = Tension(sim);
    if (f < 0.0) {
      u_break = u;
      break;
    }
    const double expected = u <= u_rev ? f_rev - kKn * kArea * (u_rev - u) : Expected(u, ratio);
    ASSERT_NEAR(expected, f, 1e-6 * kFc) << "reloading at " << u;
  }
  EXPECT_NEAR((1.0 + ratio) * kUp, u_break, 1.01 * kDu);
}

// The damage is bond state: a run continued from a checkpoint taken during the softening goes on as
// the uninterrupted one, bit for bit.
TEST(BondSoftening, ASofteningBondContinuesFromACheckpointBitForBit) {
  const Model m = SofteningModel(3.0);
  Simulation straight(m, HeavyPair());
  SetOpeningSpeed(straight, kSpeed);
  straight.FormBonds();
  const int half = static_cast<int>(2.0 * kUp / kDu);
  { const StepStatus st = straight.Run(half); ASSERT_TRUE(st.ok()) << st.message; }
  ASSERT_GT(straight.state().bonds.state[0].damage, 0.0);
  const std::string path = ScratchPath("softening.ckpt");
  SaveCheckpoint(path, straight.state());
  Simulation resumed(m, LoadCheckpoint(path).state);
  std::filesystem::remove(path);
  EXPECT_EQ(straight.state().bonds.state[0].damage, resumed.state().bonds.state[0].damage);
  for (int k = 0; k < half; ++k) {
    straight.Step();
    resumed.Step();
    ASSERT_EQ(straight.state().bonds.intact[0], resumed.state().bonds.intact[0]) << "step " << k;
    ASSERT_EQ(straight.state().bonds.state[0].fn, resumed.state().bonds.state[0].fn) << "step " << k;
    ASSERT_EQ(straight.state().bonds.state[0].damage, resumed.state().bonds.state[0].damage) << "step " << k;
  }
}

}  // namespace
}  // namespace agglofit::testing
