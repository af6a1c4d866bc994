#include "agglofit/engine/model_config.h"

#include <cmath>
#include <limits>
#include <fstream>
#include <sstream>

namespace agglofit::engine {

namespace {

Material ParseMaterial(JsonReader r) {
  Material m;
  TruncatedNormalPsd& p = m.psd;
  p.mean_m = r.Number("radius_mean_m", "m", Range::Positive(), 20e-6);
  p.sd_m = r.Number("radius_sd_m", "m", Range::NonNegative(), 7.5e-6);
  p.min_m = r.Number("radius_min_m", "m", Range::Positive(), 5e-6);
  p.max_m = r.Number("radius_max_m", "m", Range::Positive(), 36e-6);
  if (p.max_m < p.min_m) r.Fail("radius_max_m", "must not be below radius_min_m");
  if (p.mean_m < p.min_m || p.mean_m > p.max_m) r.Fail("radius_mean_m", "must lie within [radius_min_m, radius_max_m]");
  m.solid_density = r.Number("solid_density_kg_m3", "kg/m^3", Range::Positive(), 1540.0);
  m.density_scale = r.Number("density_scale", "-", Range::Positive(), 1e6);
  r.Finish();
  return m;
}

// A stiffness that Table 1 gives as a mean [N/m] and, with eq4, the material constant [Pa] it comes
// from (k = factor r_mean constant): either may be given, and the other follows at the mean radius.
// Both are written to the resolved configuration, so both given must agree.
double StiffnessAndConstant(JsonReader& r, const char* stiffness_key, const char* unit, const Range& range,
                            double table_default, const char* constant_key, double factor, double r_mean,
                            double* constant) {
  if (!constant) return r.Number(stiffness_key, unit, range, table_default);
  const bool has_k = r.Has(stiffness_key), has_c = r.Has(constant_key);
  double k;
  if (has_c && !has_k) {
    *constant = r.Number(constant_key, "Pa", range, std::nullopt);
    k = r.Number(stiffness_key, unit, range, factor * r_mean * *constant);
  } else {
    k = r.Number(stiffness_key, unit, range, table_default);
    *constant = r.Number(constant_key, "Pa", range, k / (factor * r_mean));
  }
  if (has_k && has_c && std::abs(factor * r_mean * *constant - k) > 1e-9 * std::abs(k)) {
    std::ostringstream s;
    s << "got " << *constant << " Pa, which gives " << stiffness_key << " = " << factor * r_mean * *constant << " "
      << unit << " at the mean radius " << r_mean << " m, but " << stiffness_key << " = " << k
      << " was given too; expected one of the two, or both in agreement (\"stiffness_scaling\": \"eq4\")";
    r.Fail(constant_key, s.str());
  }
  return k;
}

PaperContactLaw ParsePaperContact(JsonReader& r, const Material& mat, double& wall_friction) {
  PaperContactLaw law;
  // Default eq4 (SPEC "Normal contact"): k1 = 5 r* p_y (Eq. 4) and kc = pi k r* (Eq. 8). Table 1's
  // k1 = 3e4 N/m and kc = 300 N/m are these at the mean radius (r* = r: a mean sphere on a wall).
  const std::string scaling = r.Choice("stiffness_scaling", {"eq4", "equivalent_radius", "uniform"}, "eq4");
  const bool eq4 = scaling == "eq4";
  const double r_mean = mat.psd.mean_m;
  double p_y = 0.0, k_adh = 0.0;
  const double k1 = StiffnessAndConstant(r, "k1_N_m", "N/m", Range::Positive(), 3e4, "yield_strength_Pa", 5.0,
                                         r_mean, eq4 ? &p_y : nullptr);
  if (r.Has("k2_N_m") && r.Has("restitution"))
    r.Fail("k2_N_m", "give either k2_N_m or restitution (k2 = k1 / e^2, Eq. 5), not both");
  double k2, e;
  if (r.Has("k2_N_m")) {
    k2 = r.Number("k2_N_m", "N/m", Range::Positive(), std::nullopt);
    if (k2 < k1) {
      std::ostringstream s;
      s << "got " << k2 << " N/m; expected k2 >= k1 = " << k1 << " N/m (unloading is stiffer than loading)";
      r.Fail("k2_N_m", s.str());
    }
    e = std::sqrt(k1 / k2);
  } else {
    e = r.Number("restitution", "-", {0.0, 1.0, true, false}, 0.5);
    k2 = k1 / (e * e);
  }
  const double kc = StiffnessAndConstant(r, "kc_N_m", "N/m", Range::NonNegative(), 300.0,
                                         "adhesion_energy_density_Pa", kPi, r_mean, eq4 ? &k_adh : nullptr);
  double kt = k1;
  if (const nlohmann::json* v = r.Raw("kt")) {
    if (v->is_string() && *v == "k1") kt = k1;
    else if (v->is_string() && *v == "k2") kt = k2;
    else if (v->is_number() && v->get<double>() > 0) kt = v->get<double>();
    else r.Fail("kt", "got " + v->dump() + "; expected \"k1\", \"k2\" or a positive stiffness [N/m]");
  } else {
    r.Record("kt", "k1");
  }
  if (scaling == "uniform") {
    law.scale_with_r_eff = false;
    law.k1_coef = k1;
    law.k2_coef = k2;
    law.kc_coef = kc;
    law.kt_coef = kt;
  } else if (scaling == "equivalent_radius") {
    const double r_ref = r.Number("reference_equivalent_radius_m", "m", Range::Positive(), MeanEquivalentRadius(mat.psd));
    law.k1_coef = k1 / r_ref;
    law.k2_coef = k2 / r_ref;
    law.kc_coef = kc / r_ref;
    law.kt_coef = kt / r_ref;
  } else {
    law.k1_coef = 5.0 * p_y;
    law.k2_coef = k2 / k1 * law.k1_coef;
    law.kc_coef = kPi * k_adh;
    law.kt_coef = kt / k1 * law.k1_coef;
  }
  const double ln_e = std::log(e);
  law.beta = e < 1.0 ? 4.0 / (1.0 + (kPi / ln_e) * (kPi / ln_e)) : 0.0;
  law.mu = r.Number("friction", "-", Range::NonNegative(), 0.5);
  wall_friction = r.Number("wall_friction", "-", Range::NonNegative(), 0.1);
  law.mu_roll = r.Number("rolling_friction", "-", Range::NonNegative(), 0.01);
  return law;
}

LinearContactLaw ParseLinearContact(JsonReader& r, double& wall_friction) {
  LinearContactLaw law;
  law.kn = r.Number("kn_N_m", "N/m", Range::Positive(), 1.2e5);
  law.kt = r.Number("kt_N_m", "N/m", Range::Positive(), law.kn);
  law.gamma_n = r.Number("gamma_n_per_s", "1/s", Range::NonNegative(), 4e4);
  law.gamma_t = r.Number("gamma_t_per_s", "1/s", Range::NonNegative(), 2e4);
  law.mu = r.Number("friction", "-", Range::NonNegative(), 0.5);
  wall_friction = r.Number("wall_friction", "-", Range::NonNegative(), 0.1);
  return law;
}

BondModel ParseBond(JsonReader r) {
  BondModel b;
  b.E_b = r.Number("E_b_Pa", "Pa", Range::Positive(), 220e6);
  b.sigma_c = r.Number("sigma_c_Pa", "Pa", Range::Positive(), 12e6);
  b.tau_c = r.Number("tau_c_Pa", "Pa", Range::Positive(), b.sigma_c);
  if (r.Has("poisson_ratio") && r.Has("shear_ratio")) r.Fail("shear_ratio", "give either poisson_ratio or shear_ratio, not both");
  if (r.Has("shear_ratio")) {
    b.shear_ratio = r.Number("shear_ratio", "-", Range::Positive(), std::nullopt);
  } else {
    const double nu = r.Number("poisson_ratio", "-", {-1.0, 0.5, true, false}, 0.25);
    b.shear_ratio = 1.0 / (2.0 * (1.0 + nu));
  }
  const std::string rule = r.Choice("radius_rule", {"mean_overlap", "fixed", "local"}, "mean_overlap");
  b.radius_rule = rule == "fixed" ? BondRadiusRule::kFixed : rule == "local" ? BondRadiusRule::kLocal
                                                                              : BondRadiusRule::kMeanOverlap;
  if (b.radius_rule == BondRadiusRule::kFixed) b.fixed_radius = r.Number("radius_m", "m", Range::Positive(), std::nullopt);
  else if (r.Has("radius_m")) r.Fail("radius_m", "only used with \"radius_rule\": \"fixed\"");
  b.seed = static_cast<std::uint64_t>(r.Integer("seed", 0, std::numeric_limits<std::int64_t>::max(), 1));
  b.contact_radius_factor = r.Number("contact_radius_factor", "-", {1.0, 1.5, false, false}, 1.0);
  if (b.contact_radius_factor > 1.0 && b.radius_rule == BondRadiusRule::kLocal) {
    std::ostringstream s;
    s << "got " << b.contact_radius_factor << " with \"radius_rule\": \"local\"; expected 1 with the local rule "
      << "(rb^2 = r* delta gives a bond across a gap no area), or the mean_overlap or fixed rule";
    r.Fail("contact_radius_factor", s.str());
  }
  r.Finish();
  return b;
}

}  // namespace

EngineConfig ParseEngineConfig(const nlohmann::json& j, const std::string& path, nlohmann::json* resolved) {
  JsonReader r(j, path, resolved);
  EngineConfig c;
  c.material = ParseMaterial(r.Object("material"));
  Model& m = c.model;
  {
    JsonReader cr = r.Object("contact");
    const std::string law = cr.Choice("law", {"paper", "linear"}, "paper");
    double wall_friction = 0.1;
    if (law == "paper") m.particle_contact = ParsePaperContact(cr, c.material, wall_friction);
    else m.particle_contact = ParseLinearContact(cr, wall_friction);
    m.wall_contact = ForWalls(m.particle_contact, wall_friction);
    cr.Finish();
  }
  m.bond = ParseBond(r.Object("bond"));
  m.dt = r.Number("time_step_s", "s", Range::Positive(), 3e-6);
  if (m.dt < kMinTimeStep) {
    std::ostringstream why;
    why << "got " << m.dt << " s; expected at least " << kMinTimeStep << " s (" << 3e-6 / kMinTimeStep
        << " times below the paper's 3e-6 s, against a stability bound of 1e-5 s for the default sample): a shorter "
           "step buys no accuracy and multiplies the number of steps the run takes by as much";
    r.Fail("time_step_s", why.str());
  }
  const double g = r.Number("gravity_m_s2", "m/s^2", Range::NonNegative(), 9.81);
  m.gravity = Vec3(0.0, 0.0, -g / c.material.density_scale);
  m.viscous_drag = r.Number("viscous_drag_kg_s", "kg/s", Range::NonNegative(), 0.0);
  {
    JsonReader nr = r.Object("neighbour");
    m.skin = nr.Number("skin_m", "m", Range::Positive(), 4e-6);
    m.rebuild_every = static_cast<int>(nr.Integer("rebuild_every", 0, 1000000, 0));
    m.reorder_every_builds = static_cast<int>(nr.Integer("reorder_every_builds", 0, 1000000, 20));
    nr.Finish();
  }
  {
    JsonReader kr = r.Object("checks");
    m.max_overlap_fraction = kr.Number("max_overlap_fraction", "-", {0.0, 2.0, true, false}, 2.0);
    kr.Finish();
  }
  r.Finish();
  return c;
}

}  // namespace agglofit::engine
