// viscous_bonds: rate-dependent bonds, a dashpot beside each of the bond's springs (Kelvin-Voigt).
//
// The paper's bonds are elastic-brittle and rate-independent: its platen speeds change sigma_f only
// through inertia and contact damping (+4 % from 1e-5 to 1e-3 m/s, Sec. 4.1.1, Fig. 4). Starch,
// sugar and gluten binders are viscoelastic, and tablets of such binders are stronger when broken
// faster (the signature aimed at: about +4 % per decade of platen speed; the paper's lab test ran
// at one speed, 0.033 mm/s, so it does not measure this itself). Here each intact bond carries,
// besides the loads of its springs (Eq. 9), the loads of dashpots with the retardation time tau
// beside each spring: dashpot coefficient tau kn_b A on the normal opening rate, tau kt_b A on the
// shear rate, tau kt_b J on the twist rate and tau kn_b J/2 on the bending rate (through the
// engine's AddLoads hook, with the kinematics of the step). The viscous normal stress is tau E_b
// de/dt with the bond strain rate de/dt = v_n / (ri + rj). The dashpot of a softened bond
// (bond_softening) is scaled like its springs' capacity, by 1 - damage. The break criterion (Eq.
// 11) is on the springs' stress alone (a critical elastic stretch of the bridge): the dashpot's
// stress comes on top, so a bond stretched at the rate de/dt carries sigma_c + tau E_b de/dt at its
// break. For a bond loaded from zero at a constant rate that is a rise of tau / t, t the time to
// its strength; a tablet's peak rises by about tau / t_peak (t_peak the platen time to the peak),
// linear in the platen speed: from v to 10 v it adds about 9 tau / t_peak(v), so +4 % per decade is
// matched at one speed by tau ~ 0.0044 t_peak(v) (a single dashpot gives a linear, not a
// logarithmic, rate law). The default is that for the default protocol: 5,000 particles (D = 0.867
// mm) at 1e-3 m/s peak at dL/D ~ 0.025, t_peak ~ 0.02 s, tau ~ 1e-4 s. tau is thus a parameter of
// the simulated speed: the DEM's platens close ~350 times faster in strain rate than the lab's
// 0.033 mm/s on 10 mm, and a dashpot matched at the lab's rate (tau ~ 0.03 s) would more than
// double the DEM's peak. If the dashpot counted in the criterion, a faster bond would break at a
// smaller stretch and the tablet would not be stronger: the lab's sign rules that out. Signature on
// the curve: a higher peak at a higher platen speed, a slightly steeper start (the dashpots'
// share), no change at quasi-static speeds. The dashpot is explicit: with the half-step velocities
// of velocity Verlet a bond mode is stable while dt (dt + 2 tau k_b / k) < (2/w)^2
// (time_step_guard.h), which the guard checks pair by pair as it does the springs; on a
// 1,000-particle tablet of 153 MPa its bound is 1.06e-5 s without dashpots, 4.4e-6 s at tau = 1e-4
// s and 3.1e-6 s at 1.5e-4 s, so dt = 3e-6 s carries tau up to ~1.5e-4 s. tau = 0 is the paper's
// model bit for bit. Parameters: retardation_time_s tau [s], 1e-7 - 1e-2, default 1e-4. Acts in the
// diametral stage (the bond loads of every step).
#include "agglofit/protocol/effects/effect.h"

namespace agglofit::protocol::effects {

namespace {

class Dashpots final : public engine::BondHooks {
 public:
  explicit Dashpots(double tau) : tau_(tau) {}
  void AddLoads(const engine::BondKinematics& k, const engine::ParallelBondState& b,
                engine::ContactResult& out) const override {
    const double vn = k.v_rel.dot(k.n), wn = k.w_rel.dot(k.n);
    const engine::Vec3 vt = k.v_rel - vn * k.n, wt = k.w_rel - wn * k.n;
    const double tau = tau_ * (1.0 - b.damage);
    const double a = b.Area(), j = b.PolarMoment();
    // The dashpots' loads, signed like the increments of the springs (parallel_bond.h) over tau.
    engine::ParallelBondState viscous;
    viscous.fn = -vn * (tau * b.kn_b * a);
    viscous.ft = -vt * (tau * b.kt_b * a);
    viscous.mn = -wn * (tau * b.kt_b * j);
    viscous.mt = -wt * (tau * b.kn_b * 0.5 * j);
    engine::ContactResult r;
    engine::ParallelBondLoads(k.n, k.r_i, k.r_j, viscous, r);
    out.force_on_j += r.force_on_j;
    out.torque_i += r.torque_i;
    out.torque_j += r.torque_j;
  }
  double DashpotTime() const override { return tau_; }
  bool AddsLoads() const override { return tau_ > 0.0; }

 private:
  double tau_;  // retardation time c / k [s]
};

}  // namespace

EffectSpec ViscousBonds() {
  return {"viscous_bonds",
          "a dashpot (retardation time tau) beside each bond spring; the break criterion stays on the "
          "springs' stress",
          StageMask::Only(Stage::kDiametral),
          {{"retardation_time_s", "s", 1e-4, 1e-7, 1e-2, true}},
          [](const EffectValues& v) {
            return std::make_shared<BondHooksEffect>(std::make_shared<Dashpots>(v.at("retardation_time_s")));
          }};
}

}  // namespace agglofit::protocol::effects
