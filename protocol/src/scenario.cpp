#include "agglofit/protocol/scenario.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace agglofit::protocol {

using namespace agglofit::engine;

namespace {

constexpr double kPaperParticles = 120000.0;
constexpr double kPaperDieDiameter = 2.5e-3;  // [m], Sec. 3
constexpr std::size_t kMaxParticles = 1000000;

SampleSpec ParseSample(JsonReader r) {
  SampleSpec s;
  s.particles = static_cast<std::size_t>(r.Integer("particles", 10, std::numeric_limits<std::int64_t>::max(), 5000));
  // A bound rather than a progress line during filling: a sample that large is a typo, not a study. The
  // paper's tablet has 120,000 particles; one of 5,000 takes about 2 min 20 s to prepare on two
  // cores, so one of 10^6 takes of order 8 hours and one of 10^7 (which fills for minutes before the
  // first progress line) days.
  if (s.particles > kMaxParticles)
    r.Fail("particles", "got " + std::to_string(s.particles) + "; expected at most " + std::to_string(kMaxParticles) +
                            " (8 x the paper's 120,000; a tablet of 10^6 particles takes of order 8 hours to prepare "
                            "on two cores)");
  s.seed = static_cast<std::uint64_t>(r.Integer("seed", 0, std::numeric_limits<std::int64_t>::max(), 1));
  const double scaled = kPaperDieDiameter * std::cbrt(static_cast<double>(s.particles) / kPaperParticles);
  s.die_diameter = r.Number("die_diameter_m", "m", Range::Positive(), scaled);
  s.fill_solid_fraction = r.Number("fill_solid_fraction", "-", {0.0, 0.45, true, false}, 0.30);
  if (r.Has("settle")) {
    JsonReader st = r.Object("settle");
    s.settle_gravity = st.Number("gravity_m_s2", "m/s^2", Range::Positive(), 9.81e-3);
    s.settle_kinetic_energy_ratio = st.Number("kinetic_energy_ratio", "-", {0.0, 1.0, true, true}, 0.01);
    s.settle_max_steps = st.Integer("max_steps", 1, std::numeric_limits<std::int64_t>::max(), 2000000);
    st.Finish();
  }
  r.Finish();
  return s;
}

CompactionSpec ParseCompaction(JsonReader r) {
  CompactionSpec c;
  c.sigma_z = r.Number("sigma_z_Pa", "Pa", Range::Positive(), 153e6);
  c.piston_speed = r.Number("piston_speed_m_s", "m/s", Range::Positive(), 1e-3);
  c.approach_speed = r.Number("approach_speed_m_s", "m/s", Range::Positive(), 1e-2);
  c.approach_until = r.Number("approach_until_sigma_z_Pa", "Pa", Range::NonNegative(), 0.2e6);
  if (c.approach_until >= c.sigma_z) {
    std::ostringstream m;
    m << "got " << c.approach_until << " Pa; expected below the target sigma_z_Pa = " << c.sigma_z
      << " Pa (the fast approach must end before the target)";
    r.Fail("approach_until_sigma_z_Pa", m.str());
  }
  c.approach_confirm = r.Integer("approach_confirm_steps", 1, 100000000, 100);
  c.record_every = r.Integer("record_every_steps", 1, 100000000, 500);
  c.max_steps = r.Integer("max_steps", 1, std::numeric_limits<std::int64_t>::max(), 20000000);
  r.Finish();
  return c;
}

UnloadingSpec ParseUnloading(JsonReader r, double piston_speed) {
  UnloadingSpec u;
  u.piston_speed = r.Number("piston_speed_m_s", "m/s", Range::Positive(), piston_speed);
  u.max_steps = r.Integer("max_steps", 1, std::numeric_limits<std::int64_t>::max(), 5000000);
  r.Finish();
  return u;
}

RelaxationSpec ParseRelaxation(JsonReader r, double unloading_speed) {
  RelaxationSpec x;
  x.die_release_speed = r.Number("die_release_speed_m_s", "m/s", Range::Positive(), unloading_speed);
  x.kinetic_energy_ratio = r.Number("kinetic_energy_ratio", "-", {0.0, 1.0, true, true}, 0.01);
  x.rms_speed_fraction = r.Number("rms_speed_fraction", "-", Range::NonNegative(), 0.01);
  x.min_steps = r.Integer("min_steps", 0, std::numeric_limits<std::int64_t>::max(), 2000);
  x.max_steps = r.Integer("max_steps", 1, std::numeric_limits<std::int64_t>::max(), 1000000);
  if (x.max_steps < x.min_steps) r.Fail("max_steps", "must not be below min_steps = " + std::to_string(x.min_steps));
  x.check_every = r.Integer("check_every_steps", 1, 1000000, 50);
  x.ringing_after = r.Integer("ringing_after_steps", 0, std::numeric_limits<std::int64_t>::max(), 200000);
  x.ringing_amplitude_fraction = r.Number("ringing_amplitude_fraction", "-", Range::NonNegative(), 1e-3);
  r.Finish();
  return x;
}

DiametralSpec ParseDiametral(JsonReader r) {
  DiametralSpec d;
  d.platen_speed = r.Number("platen_speed_m_s", "m/s", Range::Positive(), 1e-3);
  d.stop_fraction = r.Number("stop_fraction_of_peak", "-", {0.0, 1.0, false, true}, 0.3);
  d.min_dLD_for_stop = r.Number("min_dLD_for_stop", "-", Range::NonNegative(), 0.005);
  d.min_broken_fraction = r.Number("min_broken_fraction", "-", {0.0, 1.0, false, false}, 0.01);
  d.max_dLD = r.Number("max_dLD", "-", {0.0, 1.0, true, true}, 0.1);
  d.output_every_dLD = r.Number("output_every_dLD", "-", {0.0, 0.1, true, false}, 3.92e-5);
  d.initial_gap = r.Number("initial_gap_m", "m", Range::NonNegative(), 0.0);
  d.rve_fraction = r.Number("rve_fraction_of_D", "-", {0.0, 1.0, true, false}, 0.1);
  d.profile_points = static_cast<int>(r.Integer("profile_points", 3, 1001, 19));
  d.seating_sigma1 = r.Number("seating_sigma1_Pa", "Pa", Range::NonNegative(), 5e3);
  d.seating_tolerance = r.Number("seating_tolerance", "-", {0.0, 1.0, true, true}, 0.1);
  d.seating_confirm = r.Integer("seating_confirm_steps", 1, 100000000, 300);
  d.seating_max_travel = r.Number("seating_max_travel_over_D", "-", {0.0, 1.0, true, true}, 0.1);
  d.platen_balance_gain = r.Number("platen_balance_gain", "-", Range::NonNegative(), 10.0);
  d.seating_min_contacts = r.Integer("seating_min_contacts", 1, 100000, 1);
  d.seating_max_steps = r.Integer("seating_max_steps", 1, std::numeric_limits<std::int64_t>::max(), 300000);
  // The bonded stage may step faster than the die stages: without the die's 153 MPa the stability
  // bound of the bonded tablet is ~3.5x engine.time_step_s. On three 5,000-particle packings a factor
  // of 2 kept sigma_f within 0.25 % and the curve up to the peak within 0.6 % rms (3 moved them by
  // 1.4 % and 5.7 %), but a 300-particle tablet's platen forces then drift 13 % apart before the peak
  // (10 % allowed; 25 % while the seating, too, ran at the factor), so the default stays 1 (README
  // "Protocol speed"). The factor applies to the loading only. The time-step guard checks it.
  if (const nlohmann::json* f = r.Raw("time_step_factor"); f && !(f->is_string() && *f == "auto")) {
    const Range factor{0.0, 100.0, true, false};
    if (!f->is_number() || !factor.Contains(f->get<double>()))
      r.Fail("time_step_factor", "got " + Excerpt(*f) + "; expected \"auto\" or a number " + factor.Describe());
    d.time_step_factor = f->get<double>();
    r.Record("time_step_factor", *f);
  } else {
    r.Record("time_step_factor", "auto");
  }
  const std::string rigid = r.Choice("rigid_motion", {"free", "seating", "held"}, "free");
  d.rigid_motion = rigid == "held"      ? DiametralSpec::RigidMotion::kHeld
                   : rigid == "seating" ? DiametralSpec::RigidMotion::kStoppedWhenSeated
                                        : DiametralSpec::RigidMotion::kFree;
  d.seating_bonds = r.Choice("seating_bonds", {"test", "reference"}, "test") == "reference"
                        ? DiametralSpec::SeatingBonds::kReference
                        : DiametralSpec::SeatingBonds::kTest;
  d.seating_reference_E_b = r.Number("seating_reference_E_b_Pa", "Pa", Range::Positive(), 220e6);
  d.seating_reference_sigma_c = r.Number("seating_reference_sigma_c_Pa", "Pa", Range::Positive(), 12e6);
  r.Finish();
  return d;
}

// effects.<name>: a registered effect, on unless "enabled": false, with its declared parameters.
// Only the effects given appear in the resolved scenario, so a scenario without effects resolves as
// it did before effects existed.
std::vector<ActiveEffect> ParseEffects(JsonReader r, const nlohmann::json* given) {
  std::vector<ActiveEffect> out;
  if (!given) return out;
  for (const auto& [name, value] : given->items()) {
    if (!FindEffect(name)) {
      std::string known;
      for (const EffectSpec& e : EffectRegistry()) known += (known.empty() ? "" : ", ") + e.name;
      r.Fail(name, "unknown effect; known: " + known);
    }
  }
  for (const EffectSpec& spec : EffectRegistry()) {
    if (!given->contains(spec.name)) continue;
    JsonReader er = r.Object(spec.name);
    bool enabled = true;
    if (const nlohmann::json* e = er.Raw("enabled")) {
      if (!e->is_boolean()) er.Fail("enabled", "got " + Excerpt(*e) + "; expected true or false");
      enabled = e->get<bool>();
    }
    er.Record("enabled", enabled);
    ActiveEffect a;
    a.spec = &spec;
    for (const EffectParameter& p : spec.parameters)
      a.values.values.emplace_back(p.key, er.Number(p.key, p.unit, {p.lo, p.hi, false, false}, p.default_value));
    er.Finish();
    if (!enabled) continue;
    a.effect = spec.make(a.values);
    out.push_back(std::move(a));
  }
  return out;
}

}  // namespace

Scenario ParseScenario(const nlohmann::json& j, const std::string& path) {
  Scenario s;
  s.resolved = nlohmann::json::object();
  JsonReader r(j, path, &s.resolved);
  {
    const nlohmann::json* e = r.Raw("engine");
    if (e && !e->is_object()) r.Fail("engine", "got " + Excerpt(*e) + "; expected an object");
    s.engine = ParseEngineConfig(e ? *e : nlohmann::json::object(), r.PathOf("engine"), &s.resolved["engine"]);
  }
  s.sample = ParseSample(r.Object("sample"));
  s.compaction = ParseCompaction(r.Object("compaction"));
  s.unloading = ParseUnloading(r.Object("unloading"), s.compaction.piston_speed);
  s.relaxation = ParseRelaxation(r.Object("relaxation"), s.unloading.piston_speed);
  s.diametral = ParseDiametral(r.Object("diametral"));
  if (const double bonded = s.diametral.time_step_factor.value_or(1.0) * s.engine.model.dt; bonded < kMinTimeStep) {
    std::ostringstream m;
    m << "got " << *s.diametral.time_step_factor << ": the bonded stage's step " << bonded
      << " s (this x engine.time_step_s) is below the shortest accepted, " << kMinTimeStep << " s";
    throw ConfigError(r.PathOf("diametral") + ".time_step_factor: " + m.str());
  }
  if (const nlohmann::json* e = r.Raw("effects")) {
    if (!e->is_object()) r.Fail("effects", "got " + Excerpt(*e) + "; expected an object of effects by name");
    s.effects = ParseEffects(JsonReader(*e, r.PathOf("effects"), &s.resolved["effects"]), e);
  }
  for (const ActiveEffect& a : s.effects)
    if (auto hooks = a.effect->BondHooks()) s.engine.model.bond.hooks.push_back(std::move(hooks));
  r.Finish();
  return s;
}

void ApplyOverride(nlohmann::json& j, const std::string& assignment) {
  const std::size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("--set " + ExcerptText(assignment) + ": expected path=value, e.g. engine.bond.E_b_Pa=200e6");
  const std::string key = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  nlohmann::json value;
  try {
    value = nlohmann::json::parse(text, JsonDepthLimit("--set " + ExcerptText(key)));
  } catch (const nlohmann::json::parse_error&) {
    value = text;  // a bare word: a string such as a law name
  }
  if (std::count(key.begin(), key.end(), '.') >= kMaxJsonDepth)
    throw ConfigError("--set " + ExcerptText(key) + ": a path deeper than " + std::to_string(kMaxJsonDepth) +
                      " levels; expected a document at most " + std::to_string(kMaxJsonDepth) + " levels deep");
  nlohmann::json* node = &j;
  std::string part;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = key.find('.', start);
    part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) throw ConfigError("--set " + ExcerptText(assignment) + ": empty name in the path '" + ExcerptText(key) + "'");
    if (!node->is_object()) {
      if (!node->is_null()) throw ConfigError("--set " + ExcerptText(assignment) + ": '" + ExcerptText(part) + "' is inside a value that is not an object");
      *node = nlohmann::json::object();
    }
    if (dot == std::string::npos) break;
    node = &(*node)[part];
    start = dot + 1;
  }
  // null removes the key, so that one of two alternative keys (poisson_ratio, shear_ratio) can
  // replace the other.
  if (value.is_null())
    node->erase(part);
  else
    (*node)[part] = value;
}

}  // namespace agglofit::protocol
