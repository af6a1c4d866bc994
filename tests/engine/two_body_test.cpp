// Two-sphere and one-sphere scenarios with closed-form outcomes.
#include <omp.h>

#include "agglofit/engine/observables.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

// Paper law without adhesion, friction or rolling: a head-on impact is purely normal.
Model HeadOnModel(const std::string& scaling) {
  return ModelFrom({{"contact", {{"kc_N_m", 0.0}, {"rolling_friction", 0.0}, {"stiffness_scaling", scaling}}},
                    {"gravity_m_s2", 0.0},
                    {"time_step_s", 2e-8}});
}

double RunUntilSeparated(Simulation& sim, int max_steps) {
  for (int k = 0; k < max_steps; ++k) {
    { const StepStatus st_ = sim.Step(); EXPECT_TRUE(st_.ok()) << st_.message; }
    const Particles& p = sim.state().particles;
    if (k > 10 && (p.x(1) - p.x(0)).norm() > p.r(0) + p.r(1) + 1e-7) break;
  }
  const Particles& p = sim.state().particles;
  return p.v(1).x() - p.v(0).x();
}

TEST(HeadOnCollision, RestitutionEqualsSqrtK1OverK2) {
  // Loading on k1 to delta_max stores 1/2 k1 delta_max^2; unloading on k2 returns 1/2 k2 (delta_max -
  // delta_n0)^2 = 1/2 k1^2/k2 delta_max^2, so e = sqrt(k1/k2) = 0.5 for Table 1 (Eq. 5), for any
  // radii and for both stiffness scalings. Tolerance: time discretisation, 50 steps per half period.
  struct Case {
    double r1, r2;
    std::string scaling;
  };
  for (const Case& c : {Case{20e-6, 20e-6, "eq4"}, Case{8e-6, 30e-6, "eq4"}, Case{8e-6, 30e-6, "equivalent_radius"},
                        Case{15e-6, 25e-6, "uniform"}}) {
    const double v = 0.05;
    Simulation sim(HeadOnModel(c.scaling), TwoSpheres(c.r1, c.r2, c.r1 + c.r2 + 2e-8, Vec3(v, 0, 0), Vec3(-v, 0, 0)));
    const double v_after = RunUntilSeparated(sim, 200000);
    ExpectRelNear(0.5, v_after / (2 * v), 5e-3, "restitution, radii " + std::to_string(c.r1) + ", " + c.scaling);
  }
}

TEST(HeadOnCollision, MechanicalEnergyNeverRisesInADissipativeImpact) {
  // Oblique impact with friction, tangential dashpot and rolling resistance: kinetic energy plus the
  // elastic energy stored in the normal spring (1/2 f_n^2 / k2 on the elastic line) and the tangential
  // spring (1/2 kt |xi|^2) can only decrease. Tolerance: Verlet's O((omega dt)^2) energy wobble.
  const Model m = ModelFrom({{"contact", {{"kc_N_m", 0.0}}}, {"gravity_m_s2", 0.0}, {"time_step_s", 2e-8}});
  const auto& law = std::get<PaperContactLaw>(m.particle_contact);
  State s = TwoSpheres(20e-6, 12e-6, 32e-6 + 2e-8, Vec3(0.05, 0.02, 0), Vec3(-0.05, -0.02, 0.01));
  s.particles.x(1).y() = 6e-6;  // off-centre
  s.particles.x(1).x() = std::sqrt(std::pow(32e-6 + 2e-8, 2) - 36e-12);
  s.particles.w(0) = Vec3(0, 0, 300.0);
  Simulation sim(m, std::move(s));
  auto energy = [&] {
    const State& st = sim.state();
    double e = ComputeKineticEnergy(st.particles).total();
    for (std::size_t k = 0; k < st.pairs.size(); ++k) {
      const Particles& p = st.particles;
      const double r_eff = p.r(0) * p.r(1) / (p.r(0) + p.r(1));
      const HystereticStiffness stiff = law.Stiffness(r_eff);
      const double delta = p.r(0) + p.r(1) - (p.x(1) - p.x(0)).norm();
      const ContactHistory& h = st.pairs.history[k];
      if (delta > 0 && delta > h.delta_n0) e += 0.5 * stiff.k2 * std::pow(delta - h.delta_n0, 2);
      e += 0.5 * law.kt_coef * r_eff * h.xi.squaredNorm();
    }
    return e;
  };
  const double e0 = energy();
  // Lower bound of the loss: e = 0.5 removes 3/4 of the energy of the normal relative motion,
  // 1/2 m* v_n^2 with v_n the initial approach speed along the line of centres.
  const Particles& p0 = sim.state().particles;
  const Vec3 n0 = (p0.x(1) - p0.x(0)).normalized();
  const double vn = (p0.v(1) - p0.v(0)).dot(n0);
  const double normal_loss = 0.75 * 0.5 * (p0.m(0) * p0.m(1) / (p0.m(0) + p0.m(1))) * vn * vn;
  double e_max = e0;
  for (int k = 0; k < 20000; ++k) {
    { const StepStatus st_ = sim.Step(); ASSERT_TRUE(st_.ok()) << st_.message; }
    e_max = std::max(e_max, energy());
  }
  EXPECT_LE(e_max, e0 * (1 + 1e-6)) << "energy rose during the impact";
  EXPECT_LT(energy(), e0 - normal_loss * (1 - 1e-3)) << "the impact dissipates at least the normal part";
}

TEST(FreeFall, PositionIsHalfGTSquared) {
  // Velocity Verlet integrates a constant force exactly: z = z0 - g t^2 / 2, v = -g t.
  // Unscaled density: the stability bound of a lone sphere's possible contacts is then about 3e-8 s.
  const Model m = ModelFrom({{"material", {{"density_scale", 1.0}}}, {"gravity_m_s2", 9.81}, {"time_step_s", 2e-8}});
  State s;
  s.particles.Add(Vec3(0, 0, 1.0), 20e-6, 1540.0, 1);
  Simulation sim(m, std::move(s));
  { const StepStatus st_ = sim.Run(50000); ASSERT_TRUE(st_.ok()) << st_.message; }
  const double t = 50000 * 2e-8;
  ExpectRelNear(1.0 - 0.5 * 9.81 * t * t, sim.state().particles.x(0).z(), 1e-12, "height");
  ExpectRelNear(-9.81 * t, sim.state().particles.v(0).z(), 1e-9, "velocity");
}

TEST(ScaledGravity, GravityIsDividedByTheDensityScale) {
  // Sec. 3: density x 1e6 and gravity / 1e6 keep the weight m g of each particle unchanged.
  const Model m = ModelFrom({});
  ExpectRelNear(-9.81e-6, m.gravity.z(), 1e-15, "scaled gravity");
}

}  // namespace
}  // namespace agglofit::testing

namespace agglofit::testing {
namespace {

TEST(StateChecks, DeepOverlapsPassAndASphereInsideItsNeighbourStops) {
  // A 6 um sphere pressed into a 30 um one: at 1.9 of its radius the pair is still a contact (Eq. 4
  // compacts reach ~1.5 at 153 MPa); beyond 2 the small sphere lies wholly inside the large one
  // (centre distance below 30 - 6 um) and the step reports it, naming the sphere.
  const double r_small = 6e-6, r_big = 30e-6;
  for (const double fraction : {1.9, 2.05}) {
    Simulation sim(HeadOnModel("eq4"),
                   TwoSpheres(r_big, r_small, r_big + r_small - fraction * r_small, Vec3::Zero(), Vec3::Zero()));
    const StepStatus st = sim.Step();
    if (fraction < 2.0) {
      EXPECT_TRUE(st.ok()) << st.message;
    } else {
      EXPECT_EQ(st.code, StepStatus::Code::kRunawayOverlap) << st.message;
      EXPECT_NE(st.message.find("pushed through"), std::string::npos) << st.message;
      EXPECT_NE(st.message.find("particle 2"), std::string::npos) << st.message;
    }
  }
}

TEST(ObliqueCollision, AngularMomentumIsConservedWithTheLeverArmsToTheContactPoint) {
  // Off-centre, frictional impact of two spinning spheres (no rolling torque, no gravity, no walls):
  // the tangential force acts at one point for both spheres, the middle of the overlap, whose lever
  // arms r - delta/2 add up to the centre distance, so sum m x cross v + I w is conserved exactly (up
  // to round-off). Full radii as lever arms would change it by delta n cross f_t per step.
  const Model m = ModelFrom({{"contact", {{"rolling_friction", 0.0}}}, {"gravity_m_s2", 0.0}, {"time_step_s", 2e-8}});
  State s = TwoSpheres(20e-6, 12e-6, 32e-6 + 2e-8, Vec3(0.05, 0.02, 0), Vec3(-0.05, -0.02, 0.01));
  s.particles.x(1).y() = 6e-6;
  s.particles.x(1).x() = std::sqrt(std::pow(32e-6 + 2e-8, 2) - 36e-12);
  s.particles.w(0) = Vec3(0, 0, 300.0);
  s.particles.w(1) = Vec3(100.0, 0, -200.0);
  Simulation sim(m, std::move(s));
  auto angular_momentum = [&] {
    const Particles& p = sim.state().particles;
    Vec3 L = Vec3::Zero();
    for (std::size_t i = 0; i < p.size(); ++i) L += p.m(i) * p.x(i).cross(p.v(i)) + p.w(i) / p.inv_I(i);
    return L;
  };
  const Vec3 L0 = angular_momentum();
  double max_change = 0.0, max_torque_impulse = 0.0;
  for (int k = 0; k < 20000; ++k) {
    { const StepStatus st_ = sim.Step(); ASSERT_TRUE(st_.ok()) << st_.message; }
    max_change = std::max(max_change, (angular_momentum() - L0).norm());
    max_torque_impulse = std::max(max_torque_impulse, sim.state().particles.t(0).norm() * 2e-8);
  }
  ASSERT_GT(max_torque_impulse, 0.0) << "the contact never turned the spheres";
  EXPECT_LE(max_change, 1e-9 * L0.norm()) << "angular momentum changed by " << max_change << " of " << L0.norm();
}

}  // namespace
}  // namespace agglofit::testing
