// The linear spring-dashpot law (laws/linear_spring_dashpot.h) against its closed forms.
#include "agglofit/engine/laws/linear_spring_dashpot.h"

#include <cmath>

#include "test_util.h"

namespace agglofit::testing {
namespace {

constexpr double kMeff = 1e-6;  // [kg]

ContactGeometry Touching(double delta, const Vec3& v_rel, double dt) {
  ContactGeometry g = RestingGeometry(delta, 20e-6, 30e-6, 2 * kMeff, 2 * kMeff, dt);
  g.v_rel = v_rel;
  return g;
}

TEST(LinearContactLaw, HeadOnImpactHasTheRestitutionAndDurationOfTheDampedOscillator) {
  // For the overlap, m* delta'' = -f_n = -kn delta - m* gamma_n delta' (v_n = -delta'): a damped
  // oscillator of omega_0 = sqrt(kn / m*) and zeta = gamma_n / (2 omega_0). The contact lasts half a
  // damped period, t_c = pi / (omega_0 sqrt(1 - zeta^2)), and the bodies leave at
  // e = exp(-pi zeta / sqrt(1 - zeta^2)) of the impact speed. Defaults: omega_0 = 3.464e5 1/s,
  // zeta = 0.05774, e = 0.8339, t_c = 9.085e-6 s.
  const LinearContactLaw law;
  const double w0 = std::sqrt(law.kn / kMeff), zeta = law.gamma_n / (2 * w0);
  const double e = std::exp(-kPi * zeta / std::sqrt(1 - zeta * zeta));
  const double t_c = kPi / (w0 * std::sqrt(1 - zeta * zeta));
  ExpectRelNear(0.8339, e, 1e-4, "hand value of e");
  ExpectRelNear(9.085e-6, t_c, 1e-3, "hand value of t_c");
  // Velocity Verlet on the overlap with the kernel's force, dt = t_c / 9085: the integration error
  // (O((omega dt)^2) and the half-step lag of the damping, gamma dt ~ 4e-5) is far below 1e-3.
  const double dt = 1e-9, v0 = 0.1;
  double delta = 0.0, rate = v0, t = 0.0;  // rate = d delta / dt
  ContactHistory h;
  double force = 0.0;
  while (true) {
    rate += 0.5 * dt * (-force / kMeff);
    delta += dt * rate;
    t += dt;
    if (delta <= 0.0) break;
    force = law.Evaluate(Touching(delta, Vec3(-rate, 0, 0), dt), h).force_on_j.x();
    rate += 0.5 * dt * (-force / kMeff);
  }
  ExpectRelNear(e, -rate / v0, 1e-3, "restitution coefficient");
  ExpectRelNear(t_c, t, 1e-3, "contact duration");
}

TEST(LinearContactLaw, NormalForceIsTheSpringAtRestAndAddsTheDashpotWhenApproaching) {
  const LinearContactLaw law;
  ContactHistory h;
  // kn delta = 1.2e5 x 1e-7 = 0.012 N; approaching at 0.1 m/s adds m* gamma_n 0.1 = 4e-3 N.
  ExpectRelNear(0.012, law.Evaluate(Touching(1e-7, Vec3::Zero(), 1e-8), h).force_on_j.x(), 1e-12, "f_n at rest");
  ExpectRelNear(0.016, law.Evaluate(Touching(1e-7, Vec3(-0.1, 0, 0), 1e-8), h).force_on_j.x(), 1e-12,
                "f_n approaching");
}

TEST(LinearContactLaw, TangentialSpringSticksThenSlidesAtTheCoulombLimit) {
  // f_n = kn delta = 0.012 N, limit mu f_n = 6e-3 N. Sliding at v_t = 1e-3 m/s with dt = 1e-8 s, the
  // spring stretches by 1e-11 m per step: f_t = -(kt xi + m* gamma_t v_t) = -(1.2e-6 k + 2e-5) N after k
  // steps, which reaches the limit at xi = (6e-3 - 2e-5) / 1.2e5 = 4.9833e-8 m, step 4983.
  const LinearContactLaw law;
  const Vec3 vt(0, 1e-3, 0);
  ContactHistory h;
  ContactResult c = law.Evaluate(Touching(1e-7, vt, 1e-8), h);
  ExpectRelNear(-(1.2e-6 + 2e-5), c.force_on_j.y(), 1e-9, "f_t after one step");
  // Lever arms: the torque on i is -r_i n x f_t, on j -r_j n x f_t (20 and 30 um).
  ExpectRelNear(-20e-6 * c.force_on_j.y(), c.torque_i.z(), 1e-12, "torque on i");
  ExpectRelNear(-30e-6 * c.force_on_j.y(), c.torque_j.z(), 1e-12, "torque on j");
  for (int k = 2; k <= 4983; ++k) c = law.Evaluate(Touching(1e-7, vt, 1e-8), h);
  EXPECT_LT(-c.force_on_j.y(), 6e-3) << "still sticking at step 4983";
  ExpectRelNear(-(1.2e-6 * 4983 + 2e-5), c.force_on_j.y(), 1e-9, "f_t at step 4983");
  for (int k = 0; k < 1000; ++k) c = law.Evaluate(Touching(1e-7, vt, 1e-8), h);
  ExpectRelNear(-6e-3, c.force_on_j.y(), 1e-12, "f_t sliding at mu f_n");
  // On slip the spring is reset so that spring and dashpot together give the limit.
  ExpectRelNear((6e-3 - 2e-5) / 1.2e5, h.xi.y(), 1e-9, "spring elongation while sliding");
  EXPECT_EQ(h.xi.x(), 0.0) << "the spring stays in the contact plane";
}

}  // namespace
}  // namespace agglofit::testing
