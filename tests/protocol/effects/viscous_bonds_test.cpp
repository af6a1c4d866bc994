// viscous_bonds (protocol/src/effects/viscous_bonds.cpp): a bond stretched at a constant rate carries
// its spring and its dashpot in closed form and breaks on the spring's stress; tau = 0 is the
// baseline; the time-step guard refuses a dashpot that the integrator cannot carry.
#include <cmath>
#include <vector>

#include "agglofit/engine/contact_forces.h"
#include "agglofit/engine/observables.h"
#include "agglofit/engine/time_step_guard.h"
#include "agglofit/protocol/effects/effect.h"
#include "agglofit/protocol/protocol.h"
#include "fixtures/shared_tablets.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::protocol;

constexpr double kR = 20e-6, kRb = 5e-6, kEb = 220e6, kSigmaC = 12e6;
constexpr double kKnA = kEb / (2.0 * kR) * kPi * kRb * kRb;  // normal bond stiffness kn_b A [N/m]

std::shared_ptr<const engine::BondHooks> Dashpots(double tau) {
  return FindEffect("viscous_bonds")->make({{{"retardation_time_s", tau}}})->BondHooks();
}

Model BondModelWith(double tau) {
  Model m = ModelFrom({{"bond", {{"radius_rule", "fixed"}, {"radius_m", kRb}, {"E_b_Pa", kEb}, {"sigma_c_Pa", kSigmaC}}}});
  m.gravity = Vec3::Zero();
  if (tau > 0.0) m.bond.hooks.push_back(Dashpots(tau));
  return m;
}

struct Stretch {
  std::vector<double> u, force;  // opening and total bond tension (springs + dashpots) while intact
  int break_step = -1;
};

// Two spheres so heavy (density 1e20 kg/m^3) that the loads do not change their velocities: the bond
// opens at the constant rate v.
Stretch StretchAtConstantRate(double tau, double v, int steps) {
  State s;
  s.particles.Add(Vec3(0, 0, 0), kR, 1e20, 1);
  s.particles.Add(Vec3(2.0 * kR - 0.1e-6, 0, 0), kR, 1e20, 2);
  s.particles.v(0) = Vec3(-0.5 * v, 0, 0);
  s.particles.v(1) = Vec3(0.5 * v, 0, 0);
  Simulation sim(BondModelWith(tau), std::move(s));
  sim.FormBonds();
  const double gap0 = sim.state().particles.x(1).x() - sim.state().particles.x(0).x();
  Stretch out;
  for (int k = 0; k < steps; ++k) {
    const StepStatus st = sim.Step();
    EXPECT_TRUE(st.ok()) << st.message;
    if (!sim.state().bonds.intact[0]) {
      out.break_step = k;
      break;
    }
    out.u.push_back(sim.state().particles.x(1).x() - sim.state().particles.x(0).x() - gap0);
    double on_j = 0.0;
    engine::VisitBondForces(sim.state(), [&](const engine::PairForce& b) { on_j = b.force_on_j.x(); });
    out.force.push_back(-on_j);  // n = +x: tension pulls j back
  }
  return out;
}

// Spring kn A u plus dashpot tau kn A v at every step; the break comes at the same opening as without
// the dashpot (the criterion is on the spring's stress), where the bond then carries F_c + tau kn A v.
TEST(ViscousBonds, ABondStretchedAtAConstantRateCarriesItsSpringAndItsDashpot) {
  const double tau = 2e-5, v = 1e-2;
  const Stretch plain = StretchAtConstantRate(0.0, v, 500), viscous = StretchAtConstantRate(tau, v, 500);
  ASSERT_GT(plain.break_step, 10);
  EXPECT_EQ(plain.break_step, viscous.break_step) << "the dashpot must not count in the break criterion";
  for (std::size_t k = 0; k < viscous.u.size(); ++k) {
    // Loose by 1e-9 of the capacity: the opening is integrated from the velocities in both.
    ASSERT_NEAR(kKnA * (viscous.u[k] + tau * v), viscous.force[k], 1e-9 * kSigmaC * kPi * kRb * kRb) << "step " << k;
    ASSERT_NEAR(kKnA * plain.u[k], plain.force[k], 1e-9 * kSigmaC * kPi * kRb * kRb) << "step " << k;
  }
  const double capacity = kSigmaC * kPi * kRb * kRb;
  const double last = viscous.force.back(), rise = tau * v * kKnA;
  EXPECT_GT(last, capacity - kKnA * v * 3e-6 + rise) << "the last intact step carries the spring near F_c plus the dashpot";
  EXPECT_LT(last, capacity + rise * (1.0 + 1e-9));
}

// On the shared tablet's bonds, sheared for 300 steps: a dashpot with tau = 0 leaves every particle and
// bond as without the effect, bit for bit; tau > 0 does not.
TEST(ViscousBonds, ZeroRetardationTimeIsTheBaselineBitForBit) {
  auto run = [](const std::shared_ptr<const engine::BondHooks>& hooks) {
    ProtocolCheckpoint t = ReadProtocolCheckpoint(CheckpointPath(shared::ProtocolRunDir(), Stage::kRelaxation));
    Model m = ParseScenario(shared::ProtocolScenario()).engine.model;
    if (hooks) m.bond.hooks.push_back(hooks);
    Particles& p = t.state.particles;
    for (std::size_t i = 0; i < p.size(); ++i) p.v(i) = Vec3(20.0 * (p.x(i).y() - t.record.tablet_centre.y()), 0, 0);
    Simulation sim(m, std::move(t.state));
    sim.FormBonds();
    const StepStatus st = sim.Run(300);
    EXPECT_TRUE(st.ok()) << st.message;
    return std::make_pair(TrajectoryHash(sim.state().particles), sim.state().bonds.CountIntact());
  };
  const auto plain = run(nullptr), zero = run(Dashpots(0.0)), some = run(Dashpots(1e-5));
  EXPECT_EQ(plain.first, zero.first);
  EXPECT_EQ(plain.second, zero.second);
  EXPECT_NE(plain.first, some.first);
}

// A dashpot far beyond what the explicit update of one bond can carry: for the normal mode alone
// (the pair's mass m*, the bond's kn A, the contact off) velocity Verlet with the half-step velocity
// in the dashpot grows without bound once tau kn A dt / m* > 2 - (w dt)^2 / 2. The guard refuses that
// time step, and a run allowed past the guard blows up.
TEST(ViscousBonds, TheTimeStepGuardRefusesADashpotTheIntegratorCannotCarry) {
  const double m_eff = 0.5 * SphereMass(kR), dt = 3e-6;
  const double w2 = kKnA / m_eff;
  const double tau = 1.5 * (2.0 - 0.5 * w2 * dt * dt) * m_eff / (kKnA * dt);
  auto pair = [] {
    State s = TwoSpheres(kR, kR, 2.0 * kR - 0.1e-6, Vec3::Zero(), Vec3::Zero());
    return s;
  };
  {
    Simulation sim(BondModelWith(0.0), pair());
    sim.FormBonds();
    Model with = sim.model();
    with.bond.hooks.push_back(Dashpots(tau));
    try {
      sim.SetModel(with);
      FAIL() << "expected a TimeStepError for tau = " << tau << " s";
    } catch (const TimeStepError& e) {
      EXPECT_NE(std::string(e.what()).find("dashpot"), std::string::npos) << e.what();
    }
  }
  Simulation sim(BondModelWith(0.0), pair());
  sim.FormBonds();
  // Apart by 0.2 um (the contact off); the bond keeps its zero loads of the formation.
  sim.mutable_state().particles.x(1) += Vec3(0.2e-6, 0, 0);
  sim.mutable_state().particles.v(1) = Vec3(1e-4, 0, 0);
  Model with = sim.model();
  with.bond.hooks.push_back(Dashpots(tau));
  with.allow_dt_above_bound = true;
  sim.SetModel(with);
  bool blew_up = false;
  for (int k = 0; k < 400 && !blew_up; ++k) {
    const StepStatus st = sim.Step();
    const double v = sim.state().particles.v(1).norm();
    blew_up = !st.ok() || !std::isfinite(v) || v > 1.0;
  }
  EXPECT_TRUE(blew_up) << "tau = " << tau << " s should be unstable at dt = " << dt << " s";
}

}  // namespace
}  // namespace agglofit::testing
