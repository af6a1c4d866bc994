#include "agglofit/engine/time_step_guard.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace agglofit::engine {

namespace {

struct Springs {
  double kn = 0.0;  // largest normal stiffness [N/m]
  double kt = 0.0;  // tangential stiffness [N/m]
};

Springs ContactSprings(const ContactLaw& law, double r_eff) {
  return std::visit(
      [&](const auto& l) -> Springs {
        using L = std::decay_t<decltype(l)>;
        if constexpr (std::is_same_v<L, PaperContactLaw>) {
          const HystereticStiffness k = l.Stiffness(r_eff);
          const double s = l.scale_with_r_eff ? r_eff : 1.0;
          return {std::max(k.k1, k.k2), l.kt_coef * s};
        } else {
          return {l.kn, l.kt};
        }
      },
      law);
}

double SphereMass(double r, double density) { return density * 4.0 / 3.0 * kPi * r * r * r; }

}  // namespace

StabilityBound ComputeStabilityBound(const Model& model, const State& state) {
  StabilityBound best{std::numeric_limits<double>::infinity(), "no particles"};
  const Particles& p = state.particles;
  if (p.size() == 0) return best;
  // Extreme radii and the density of the sample (all particles share one material).
  const std::vector<double> all_radii = p.Radii();
  const auto [rmin_it, rmax_it] = std::minmax_element(all_radii.begin(), all_radii.end());
  const std::size_t kmin = static_cast<std::size_t>(rmin_it - all_radii.begin());
  const double density = p.m(kmin) / (4.0 / 3.0 * kPi * std::pow(p.r(kmin), 3));
  const double radii[2] = {*rmin_it, *rmax_it};

  auto consider = [&](double dt, const std::string& what) {
    if (dt < best.dt) best = {dt, what};
  };
  auto describe = [](const char* spring, double ri, double rj) {
    std::ostringstream s;
    s.precision(3);
    s << spring << " of a " << ri * 1e6 << " um sphere against ";
    if (rj > 0) s << "a " << rj * 1e6 << " um sphere";
    else s << "a wall";
    return s.str();
  };
  for (int a = 0; a < 2; ++a) {
    for (int b = a; b < 3; ++b) {  // b == 2: the wall
      const double ri = radii[a];
      const bool wall = b == 2;
      const double rj = wall ? 0.0 : radii[b];
      const double mi = SphereMass(ri, density);
      const double m_eff = wall ? mi : mi * SphereMass(rj, density) / (mi + SphereMass(rj, density));
      const double r_eff = wall ? ri : ri * rj / (ri + rj);
      const Springs s = ContactSprings(wall ? model.wall_contact : model.particle_contact, r_eff);
      if (s.kn > 0) consider(2.0 * std::sqrt(m_eff / s.kn), describe("normal contact spring", ri, rj));
      if (s.kt > 0)
        consider(2.0 * std::sqrt(2.0 / 7.0 * m_eff / s.kt), describe("tangential contact spring", ri, rj));
    }
  }
  // Bonds in parallel with the contact of the same pair. A dashpot c = tau k_b beside a bond spring
  // k_b (effects/bond_hooks.h) acts with the half-step velocity of velocity Verlet; for one mode of
  // mass m the recurrence is stable while (w dt)^2 + 2 tau w_b^2 dt < 4 (Jury's criterion), with
  // w^2 = (k + k_b)/m and w_b^2 = k_b/m, i.e. dt < 4 / (tau w_b^2 + sqrt((tau w_b^2)^2 + 4 w^2)),
  // which is 2 sqrt(m/k) without a dashpot.
  double tau = 0.0;
  for (const auto& hook : model.bond.hooks) tau = std::max(tau, hook->DashpotTime());
  auto mode_bound = [tau](double m, double k_total, double k_bond) {
    if (tau == 0.0) return 2.0 * std::sqrt(m / k_total);
    const double damping = tau * k_bond / m, w2 = k_total / m;  // tau w_b^2 [1/s], w^2 [1/s^2]
    return 4.0 / (damping + std::sqrt(damping * damping + 4.0 * w2));
  };
  const Bonds& bonds = state.bonds;
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    if (!bonds.intact[k]) continue;
    const std::uint32_t i = bonds.first[k], j = bonds.second[k];
    const ParallelBondState& b = bonds.state[k];
    const double m_eff = p.m(i) * p.m(j) / (p.m(i) + p.m(j));
    const double r_eff = p.r(i) * p.r(j) / (p.r(i) + p.r(j));
    const Springs s = ContactSprings(model.particle_contact, r_eff);
    const double I_i = 1.0 / p.inv_I(i), I_j = 1.0 / p.inv_I(j);
    const double I_eff = I_i * I_j / (I_i + I_j);
    const double a = b.Area(), jp = b.PolarMoment();
    const double dt_n = mode_bound(m_eff, s.kn + b.kn_b * a, b.kn_b * a);
    const double dt_t = mode_bound(2.0 / 7.0 * m_eff, s.kt + b.kt_b * a, b.kt_b * a);
    const double dt_bend = mode_bound(I_eff, b.kn_b * 0.5 * jp, b.kn_b * 0.5 * jp);
    const double dt_twist = mode_bound(I_eff, b.kt_b * jp, b.kt_b * jp);
    const double dt = std::min({dt_n, dt_t, dt_bend, dt_twist});
    if (dt < best.dt) {
      std::ostringstream what;
      what << "bond + contact of the pair " << p.id[i] << "-" << p.id[j] << " ("
           << (dt == dt_n ? "normal" : dt == dt_t ? "shear" : dt == dt_bend ? "bending" : "twisting")
           << ", rb " << b.rb * 1e6 << " um" << (tau > 0.0 ? ", with its dashpot" : "") << ")";
      best = {dt, what.str()};
    }
  }
  return best;
}

}  // namespace agglofit::engine
