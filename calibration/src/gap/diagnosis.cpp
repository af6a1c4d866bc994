#include "agglofit/calibration/gap/diagnosis.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "agglofit/calibration/farm.h"
#include "agglofit/calibration/fit_run.h"
#include "agglofit/calibration/fitters.h"
#include "agglofit/calibration/gap/attribution.h"
#include "agglofit/calibration/gap/regions.h"
#include "agglofit/calibration/joint_objective.h"
#include "agglofit/engine/json_reader.h"
#include "agglofit/engine/model_config.h"
#include "agglofit/protocol/effects/effect.h"
#include "agglofit/protocol/scenario.h"

namespace agglofit::calibration::gap {

using protocol::EffectSpec;

// -- conditions.json

nlohmann::json ReadGapJson(const std::string& path) {
  try {
    return engine::ReadJsonFile(path);
  } catch (const engine::ConfigError& e) {
    throw std::invalid_argument(e.what());
  }
}

namespace {

// conditions.json with each condition's curves (`with_curves`), or without any (gap-check's made cases).
ConditionsFile ReadConditionsFile(const std::string& path, const std::vector<std::string>& curves, bool with_curves) {
  auto fail = [&](const std::string& where, const std::string& what) {
    throw std::invalid_argument(path + ": " + where + ": " + what);
  };
  const nlohmann::json j = ReadGapJson(path);
  if (!j.is_object() || !j.contains("conditions") || !j["conditions"].is_array() || j["conditions"].empty())
    fail("/conditions", with_curves ? "expected a non-empty array of {\"name\", \"set\", \"curves\"}"
                                    : "expected a non-empty array of {\"name\", \"set\"}");
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  auto canonical = [](const std::string& f) {
    std::error_code ec;
    const auto c = std::filesystem::weakly_canonical(f, ec);
    return ec ? f : c.string();
  };
  std::vector<std::string> given;
  for (const std::string& c : curves) given.push_back(canonical(c));
  std::vector<int> used(given.size(), 0);
  ConditionsFile out;
  for (std::size_t i = 0; i < j["conditions"].size(); ++i) {
    const nlohmann::json& c = j["conditions"][i];
    const std::string at = "/conditions/" + std::to_string(i);
    if (!c.is_object()) fail(at, "expected an object");
    Condition cond;
    if (!c.contains("name") || !c["name"].is_string() || c["name"].get<std::string>().empty())
      fail(at + "/name", "expected a non-empty string");
    cond.name = c["name"];
    for (const Condition& o : out.conditions)
      if (o.name == cond.name) fail(at + "/name", "'" + cond.name + "' names two conditions");
    if (c.contains("set")) {
      if (!c["set"].is_object()) fail(at + "/set", "expected an object of dotted scenario keys");
      cond.set = c["set"];
    }
    if (!with_curves) {
      if (c.contains("curves")) fail(at + "/curves", "gap-check makes each condition's curves itself; expected none");
      out.conditions.push_back(std::move(cond));
      continue;
    }
    if (!c.contains("curves") || !c["curves"].is_array() || c["curves"].empty())
      fail(at + "/curves", "expected a non-empty array of curve files");
    for (std::size_t k = 0; k < c["curves"].size(); ++k) {
      if (!c["curves"][k].is_string()) fail(at + "/curves/" + std::to_string(k), "expected a file name");
      std::string f = c["curves"][k];
      if (std::filesystem::path(f).is_relative()) f = (dir / f).string();
      if (!given.empty()) {
        const auto it = std::find(given.begin(), given.end(), canonical(f));
        if (it == given.end())
          fail(at + "/curves/" + std::to_string(k), "'" + f + "' is not among the curves given with --curves");
        ++used[static_cast<std::size_t>(it - given.begin())];
      }
      cond.curves.push_back(f);
    }
    out.conditions.push_back(std::move(cond));
  }
  for (std::size_t k = 0; k < given.size(); ++k)
    if (used[k] != 1)
      throw std::invalid_argument(path + ": the curve '" + curves[k] + "' is in " + std::to_string(used[k]) +
                                  " conditions; each curve given belongs to exactly one");
  if (j.contains("held_out")) {
    if (!j["held_out"].is_string()) fail("/held_out", "expected a condition's name");
    out.held_out = j["held_out"];
    if (std::none_of(out.conditions.begin(), out.conditions.end(), [&](const Condition& c) { return c.name == out.held_out; }))
      fail("/held_out", "'" + out.held_out + "' names no condition");
  }
  return out;
}

}  // namespace

ConditionsFile ReadConditions(const std::string& path, const std::vector<std::string>& curves) {
  return ReadConditionsFile(path, curves, true);
}

ConditionsFile ReadConditionSettings(const std::string& path) { return ReadConditionsFile(path, {}, false); }

nlohmann::json ConditionScenario(const nlohmann::json& base, const Condition& c) {
  nlohmann::json scenario = base;
  for (const auto& [key, value] : c.set.items()) protocol::ApplyOverride(scenario, key + "=" + value.dump());
  return scenario;
}

std::vector<std::size_t> HeldReplicates(std::size_t R) {
  std::vector<std::size_t> held;
  if (R == 2) held.push_back(1);
  for (std::size_t r = 2; r < R; r += 3) held.push_back(r);
  return held;
}

namespace {

// Numbers as the reports print them.
std::string Num(double x, int precision = 3) {
  std::ostringstream s;
  s.precision(precision);
  s << x;
  return s.str();
}

std::string Percent(const nlohmann::json& x) { return x.is_number() ? Num(100.0 * x.get<double>(), 3) + " %" : "-"; }

// -- data and tablets of each condition

struct Prepared {
  std::string name;
  nlohmann::json scenario;   // the base scenario with the condition's settings
  CurveSet fitted;           // what the fits see
  CurveSet held;             // held-out replicates on the same grid (replicates empty: none)
  std::vector<Tablet> tablets;
  bool held_out_condition = false;
};

void Progress(const GapJob& job, const std::string& line) {
  if (job.progress) job.progress(line);
}

std::vector<Prepared> PrepareConditions(const GapJob& job, const std::string& held_condition, nlohmann::json& held_note) {
  std::vector<Prepared> out;
  for (const Condition& c : job.conditions) {
    if (c.curves.empty()) throw std::invalid_argument("condition '" + c.name + "' has no curves");
    Prepared p;
    p.name = c.name;
    p.scenario = ConditionScenario(job.scenario, c);
    std::vector<Curve> curves;
    std::vector<std::string> warnings;
    for (const std::string& f : c.curves) {
      const auto named = job.curve_names.find(f);
      for (Curve& curve : ReadCurves(f, TabletSize{}, warnings)) {
        if (named != job.curve_names.end()) curve.source = named->second + curve.source.substr(f.size());
        curves.push_back(std::move(curve));
      }
    }
    for (const std::string& w : warnings) Progress(job, "warning: " + w);
    const CurveSet all = Resample(std::move(curves), job.grid_points);
    p.held_out_condition = c.name == held_condition;
    std::vector<std::size_t> fit_idx, held_idx;
    if (held_condition.empty()) held_idx = HeldReplicates(all.replicates.size());
    for (std::size_t r = 0; r < all.replicates.size(); ++r)
      if (std::find(held_idx.begin(), held_idx.end(), r) == held_idx.end()) fit_idx.push_back(r);
    p.fitted = Subset(all, fit_idx);
    if (!held_idx.empty()) {
      p.held = Subset(all, held_idx);
      for (std::size_t r : held_idx) held_note["replicates"].push_back(all.replicates[r].source);
    }
    std::vector<std::uint64_t> seeds = job.tablet_seeds;
    if (seeds.empty())
      for (std::size_t t = 0; t < fit_idx.size(); ++t) seeds.push_back(t + 1);
    Progress(job, c.name + ": " + std::to_string(fit_idx.size()) + " fitted and " + std::to_string(held_idx.size()) +
                      " held-out replicate(s); preparing " + std::to_string(seeds.size()) + " tablet(s)");
    for (std::uint64_t s : seeds) p.tablets.push_back(PrepareTablet(p.scenario, s, job.cache));
    out.push_back(std::move(p));
  }
  return out;
}

// -- objectives

std::vector<std::string> BaseParameters() { return {"E_b", "sigma_c"}; }

std::vector<std::string> DiagnosedParameters(const EffectSpec& spec) {
  std::vector<std::string> names;
  for (const protocol::EffectParameter& p : spec.parameters)
    if (p.diagnosed) names.push_back(spec.name + "." + p.key);
  return names;
}

nlohmann::json WithEffect(nlohmann::json scenario, const EffectSpec* spec) {
  if (spec) scenario["effects"][spec->name] = nlohmann::json::object();
  return scenario;
}

// "all: evaluation 4: E_b 173.205 MPa, sigma_c 2.15443 MPa -> infeasible (the run failed on rank 1):
// tablet 1 of 3 (packing seed 1): ..." (the failure names the tablet and its seed); the rank only
// when the job has several.
std::string InfeasibleLine(const std::string& condition, const Evaluation& e, std::size_t count, const ParameterSpace& space) {
  std::string values;
  for (std::size_t k = 0; k < e.values.size(); ++k)
    values += (k ? ", " : "") + space[k].name + " " + std::to_string(e.values[k]).substr(0, 7) + " " + space[k].unit;
  const std::string where =
      e.failed_rank >= 0 && farm::WorldSize() > 1 ? " (the run failed on rank " + std::to_string(e.failed_rank) + ")" : "";
  return condition + ": evaluation " + std::to_string(count) + ": " + values + " -> infeasible" + where + ": " + e.failure;
}

// One objective over the prepared conditions that `fitted` selects, in the space of `items`.
std::unique_ptr<JointObjective> MakeObjective(const std::vector<Prepared>& conds, bool fitted, const EffectSpec* effect,
                                              const std::vector<std::string>& items, const GapJob& job) {
  const ParameterSpace space = ParameterSpace::Make(items);
  std::vector<std::string> names;
  std::vector<std::unique_ptr<CurveObjective>> parts;
  for (const Prepared& p : conds) {
    if (p.held_out_condition == fitted) continue;
    ObjectiveOptions o;
    o.log_path = job.log_path;
    o.on_evaluation = [&job, space, name = p.name](const Evaluation& e, std::size_t count) {
      if (!e.ok) Progress(job, InfeasibleLine(name, e, count, space));
    };
    names.push_back(p.name);
    parts.push_back(std::make_unique<CurveObjective>(WithEffect(p.scenario, effect), p.tablets, p.fitted, space, o));
  }
  if (parts.empty()) return nullptr;
  return std::make_unique<JointObjective>(std::move(names), std::move(parts));
}

Eigen::VectorXd Vec(const std::vector<double>& v) { return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())); }

double Rms(const std::vector<double>& r) {
  double s = 0.0;
  for (double x : r) s += x * x;
  return r.empty() ? 0.0 : std::sqrt(s / static_cast<double>(r.size()));
}

// The weighted RMS of the held-out replicates of every fitted condition, against the tablets' mean
// at an evaluation of `o` (the fit's weights, so that before and after compare on one scale).
double HeldReplicateRms(JointObjective& o, const std::vector<Prepared>& conds, const std::vector<double>& values) {
  std::vector<double> r;
  std::size_t c = 0;
  for (const Prepared& p : conds) {
    if (p.held_out_condition) continue;
    CurveObjective& part = o.part(c++);
    if (p.held.replicates.empty()) continue;
    const std::vector<double> mean = part.SimulatedMean(part.Evaluate(values));
    for (std::size_t k = 0; k < mean.size(); ++k) r.push_back((mean[k] - p.held.mean[k]) / part.weights()[k]);
  }
  return Rms(r);
}

nlohmann::json RegionsJson(const std::vector<RegionMisfit>& misfits, double condition_share) {
  nlohmann::json a = nlohmann::json::array();
  for (const RegionMisfit& m : misfits)
    a.push_back({{"region", RegionName(m.region)},
                 {"points", m.points},
                 {"dLD_from", m.dLD_from},
                 {"dLD_to", m.dLD_to},
                 {"share", m.share * condition_share},
                 {"rms", m.rms},
                 {"mean", m.mean},
                 {"model_above_data_fraction", m.positive_fraction},
                 {"too_few_points", m.too_few_points}});
  return a;
}

// Per fitted condition: its regions' part of the evaluation's misfit (shares of the joint total).
nlohmann::json Localisation(JointObjective& o, const Evaluation& e) {
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t c = 0; c < o.size(); ++c) {
    CurveObjective& part = o.part(c);
    const CurveSet& d = part.data();
    const std::vector<double> r(e.residuals.begin() + static_cast<std::ptrdiff_t>(o.offset(c)),
                                e.residuals.begin() + static_cast<std::ptrdiff_t>(o.offset(c) + part.residual_count()));
    double cost = 0.0;
    for (double x : r) cost += x * x;
    const CurveRegions regions = FindRegions(d.grid, d.mean);
    const std::vector<double> mean = part.SimulatedMean(part.Evaluate(e.values));
    const std::size_t peak = regions.peak_index;
    const double sim_peak = *std::max_element(mean.begin(), mean.end());
    out.push_back({{"condition", o.name(c)},
                   {"share", e.cost > 0 ? cost / e.cost : 0.0},
                   {"rms", Rms(r)},
                   {"peak_misfit_fraction", sim_peak / d.mean[peak] - 1.0},
                   {"regions", RegionsJson(Localise(regions, d.grid, r), e.cost > 0 ? cost / e.cost : 0.0)}});
  }
  return out;
}

nlohmann::json ValuesJson(const ParameterSpace& s, const std::vector<double>& v, const std::vector<double>& sigma = {}) {
  nlohmann::json a = nlohmann::json::array();
  for (std::size_t k = 0; k < s.size(); ++k) {
    nlohmann::json p = {{"name", s[k].name}, {"unit", s[k].unit}, {"value", v[k]}};
    if (k < sigma.size()) p["sigma"] = sigma[k];
    a.push_back(p);
  }
  return a;
}

std::string KnownEffects() {
  std::string s;
  for (const EffectSpec& e : protocol::EffectRegistry()) s += (s.empty() ? "" : ", ") + e.name;
  return s;
}

std::vector<const EffectSpec*> Candidates(const GapJob& job) {
  std::vector<const EffectSpec*> c;
  if (job.candidates.empty())
    for (const EffectSpec& e : protocol::EffectRegistry()) c.push_back(&e);
  for (const std::string& name : job.candidates) {
    const EffectSpec* e = protocol::FindEffect(name);
    if (!e) throw std::invalid_argument("unknown effect '" + name + "'; the known effects: " + KnownEffects());
    c.push_back(e);
  }
  return c;
}

struct CandidateRun {
  const EffectSpec* spec = nullptr;
  std::unique_ptr<JointObjective> fitted, held;
  std::vector<double> probe;              // the values of the probe point (base ++ effect)
  Explained screen;
  NoiseLevel noise;
  double screen_z = 0.0;
  bool refitted = false;
  FitResult refit;
  double drop = 0.0, drop_z = 0.0, bic_gain = 0.0;
  double rms_fitted = 0.0, rms_held = 0.0;
  std::string note;
};

// The condition the diagnosis holds out: the job's, or the last of several; empty with one.
std::string HeldCondition(const GapJob& job) {
  if (job.conditions.empty()) throw std::invalid_argument("the gap diagnosis needs at least one condition");
  std::string held = job.held_out;
  if (!held.empty() &&
      std::none_of(job.conditions.begin(), job.conditions.end(), [&](const Condition& c) { return c.name == held; }))
    throw std::invalid_argument("held_out '" + held + "' names no condition");
  if (held.empty() && job.conditions.size() > 1) held = job.conditions.back().name;
  return held;
}

}  // namespace

GapResult RunGap(const GapJob& job) {
  const std::string held_condition = HeldCondition(job);
  const std::vector<const EffectSpec*> candidates = Candidates(job);  // an unknown name fails before any work

  nlohmann::json held_note = {{"kind", held_condition.empty() ? "replicates" : "condition"}};
  if (!held_condition.empty()) held_note["condition"] = held_condition;
  std::vector<Prepared> conds = PrepareConditions(job, held_condition, held_note);
  bool any_held = !held_condition.empty();
  for (const Prepared& p : conds) any_held = any_held || !p.held.replicates.empty();
  if (!any_held) {
    held_note["kind"] = "none";
    held_note["note"] = "a single condition with a single replicate: nothing to hold out, so no held-out check";
  }

  // 1. The base fit.
  const std::vector<std::string> base_items = BaseParameters();
  std::unique_ptr<JointObjective> base = MakeObjective(conds, true, nullptr, base_items, job);
  std::unique_ptr<JointObjective> base_held = held_condition.empty() ? nullptr : MakeObjective(conds, false, nullptr, base_items, job);
  Progress(job, "base fit of E_b and sigma_c (" + std::to_string(job.base_evaluations) + " evaluations at most)");
  FitOptions fo;
  fo.method = "ceres";
  fo.max_evaluations = job.base_evaluations;
  const FitResult bfit = Fit(*base, fo);
  const std::vector<double> b = bfit.values;
  const Evaluation e0 = base->Evaluate(b);
  // Points asked, not points held: a rerun on the log asks for the same ones (fitters.h).
  const std::size_t base_evaluations = base->asked();
  const Eigen::VectorXd r0 = Vec(e0.residuals);
  const auto n = r0.size();
  Eigen::MatrixXd J = ResidualJacobian(*base, b).value_or(Eigen::MatrixXd(n, 0));
  const std::optional<Eigen::MatrixXd> scatter = base->PackingScatter(e0);
  const Eigen::MatrixXd S = scatter ? *scatter : Eigen::MatrixXd::Identity(n, n);
  const double rms0 = Rms(e0.residuals);
  const double held0 = base_held ? Rms(base_held->Evaluate(b).residuals) : HeldReplicateRms(*base, conds, b);
  Progress(job, "base fit: weighted RMS " + std::to_string(rms0) + ", held out " + std::to_string(held0));

  // 2-3. Screening at the probes.
  const Prepared& first = *std::find_if(conds.begin(), conds.end(), [](const Prepared& p) { return !p.held_out_condition; });
  protocol::ProbeContext probe_ctx;
  {
    const auto peak = std::max_element(first.fitted.mean.begin(), first.fitted.mean.end());
    probe_ctx.peak_sigma1_Pa = *peak;
    probe_ctx.peak_dLD = first.fitted.grid[static_cast<std::size_t>(peak - first.fitted.mean.begin())];
    probe_ctx.diameter_m = 2.0 * first.tablets.front().state.record.tablet_radius;
    probe_ctx.thickness_m = first.tablets.front().state.record.tablet_thickness;
  }
  std::vector<CandidateRun> runs;
  for (const EffectSpec* spec : candidates) {
    CandidateRun run;
    run.spec = spec;
    std::vector<std::string> items = base_items;
    const std::vector<std::string> diag = DiagnosedParameters(*spec);
    items.insert(items.end(), diag.begin(), diag.end());
    run.fitted = MakeObjective(conds, true, spec, items, job);
    if (!held_condition.empty()) run.held = MakeObjective(conds, false, spec, items, job);
    const protocol::EffectValues pv = protocol::ProbeValues(*spec, probe_ctx);
    run.probe = b;
    for (const protocol::EffectParameter& p : spec->parameters)
      if (p.diagnosed) run.probe.push_back(pv.at(p.key));
    Evaluation ep = run.fitted->Evaluate(run.probe);
    for (int retry = 0; !ep.ok && retry < 2; ++retry) {
      std::vector<double> weaker = WeakerProbe(*spec, run.probe, b.size());
      if (weaker.empty()) break;
      Progress(job, "screen " + spec->name + ": infeasible at its probe, halfway towards off: " + ep.failure);
      run.probe = std::move(weaker);
      ep = run.fitted->Evaluate(run.probe);
    }
    if (!ep.ok) {
      run.note = "infeasible at its probe: " + ep.failure;
      Progress(job, "screen " + spec->name + ": " + run.note);
      runs.push_back(std::move(run));
      continue;
    }
    const Eigen::MatrixXd g = Vec(ep.residuals) - r0;
    run.screen = ExplainBeyondBase(r0, J, g);
    run.noise = ExplainedByNoise(J, g, S);
    run.screen_z = run.noise.Z(run.screen.beyond_base);
    if (run.screen.step.size() && run.screen.step(0) < 0.0) {
      run.note = "the data want the opposite of switching it on (least-squares step " + std::to_string(run.screen.step(0)) + ")";
      run.screen_z = std::min(run.screen_z, 0.0);
    }
    Progress(job, "screen " + spec->name + ": explains " + std::to_string(100.0 * run.screen.fraction) +
                      " % beyond E_b and sigma_c, noise z " + std::to_string(run.screen_z));
    runs.push_back(std::move(run));
  }

  // 4. Refit the best screened candidates.
  std::vector<std::size_t> order(runs.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t c) { return runs[a].screen_z > runs[c].screen_z; });
  std::size_t refits = 0;
  for (std::size_t i : order) {
    CandidateRun& run = runs[i];
    if (refits >= job.refit_candidates || run.screen_z < job.screen_z) continue;
    ++refits;
    Progress(job, "refit with " + run.spec->name + " (" + std::to_string(job.refit_evaluations) + " evaluations at most)");
    FitOptions ro = fo;
    ro.max_evaluations = job.refit_evaluations;
    ro.start = run.probe;
    try {
      run.refit = Fit(*run.fitted, ro);
    } catch (const std::exception& ex) {
      run.note = std::string("refit failed: ") + ex.what();
      continue;
    }
    run.refitted = true;
    const double q = static_cast<double>(run.refit.values.size() - b.size());
    run.drop = e0.cost - run.refit.cost;
    // The null of the refit's drop: q signature directions of the size the screen measured.
    const NoiseLevel null_q{q * run.noise.mean, std::sqrt(q) * run.noise.sd};
    run.drop_z = null_q.Z(run.drop);
    run.bic_gain = run.drop - q * std::log(static_cast<double>(n));
    run.rms_fitted = Rms(run.fitted->Evaluate(run.refit.values).residuals);
    run.rms_held = run.held ? Rms(run.held->Evaluate(run.refit.values).residuals)
                            : HeldReplicateRms(*run.fitted, conds, run.refit.values);
    Progress(job, "refit with " + run.spec->name + ": weighted RMS " + std::to_string(rms0) + " -> " +
                      std::to_string(run.rms_fitted) + ", held out " + std::to_string(held0) + " -> " +
                      std::to_string(run.rms_held) + ", drop z " + std::to_string(run.drop_z));
  }

  // 5-6. Verdict.
  // Among the refits whose drop stands out of the noise (drop z) and that also shrink the held-out
  // gap, the one that removes the most misfit beyond what noise would let it remove. The z alone does
  // not rank: an effect moving the curve along a direction of little packing noise reaches a high z
  // with a small drop.
  auto excess = [](const CandidateRun& r) {
    return r.drop - static_cast<double>(r.refit.values.size() - 2) * r.noise.mean;
  };
  auto shrink = [](double before, double after) { return before > 0.0 ? 1.0 - after / before : 0.0; };
  std::vector<RefitOutcome> outcomes;
  for (const CandidateRun& run : runs)
    outcomes.push_back({run.refitted, run.drop_z, run.refitted ? excess(run) : 0.0, shrink(rms0, run.rms_fitted),
                        !any_held || run.rms_held < held0});
  const VerdictChoice choice = ChooseVerdict(outcomes, job);
  const CandidateRun* best = choice.best >= 0 ? &runs[static_cast<std::size_t>(choice.best)] : nullptr;
  const CandidateRun* small = choice.small >= 0 ? &runs[static_cast<std::size_t>(choice.small)] : nullptr;
  // The ranking: the refitted candidates by that excess drop, then the others by their screening z.
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t c) {
    if (runs[a].refitted != runs[c].refitted) return runs[a].refitted;
    return runs[a].refitted ? excess(runs[a]) > excess(runs[c]) : runs[a].screen_z > runs[c].screen_z;
  });

  GapResult result;
  nlohmann::json& j = result.json;
  if (best) {
    j["verdict"] = {{"effect", best->spec->name},
                    {"shrink_fitted", shrink(rms0, best->rms_fitted)},
                    {"shrink_held_out", any_held ? nlohmann::json(shrink(held0, best->rms_held)) : nlohmann::json(nullptr)},
                    {"drop_z", best->drop_z},
                    {"parameters", ValuesJson(best->fitted->space(), best->refit.values, best->refit.sigma)}};
  } else {
    std::string why = "no effect's refit lowered the misfit by more than " + Num(job.verdict_z) + " noise sd" +
                      (any_held ? " while also shrinking the held-out gap" : "") + " and by at least " +
                      Percent(job.min_shrink) + " of the weighted RMS misfit";
    if (small)
      why += " (the best that stood out of the noise, " + small->spec->name + ", shrinks it by " +
             Percent(shrink(rms0, small->rms_fitted)) + " on the fitted data and by " +
             (any_held ? Percent(shrink(held0, small->rms_held)) : std::string("-")) + " held out)";
    j["verdict"] = {{"effect", "none"}, {"shrink_fitted", 0.0}, {"shrink_held_out", any_held ? nlohmann::json(0.0) : nlohmann::json(nullptr)},
                    {"reason", why}};
  }
  j["base_fit"] = {{"parameters", ValuesJson(base->space(), b, bfit.sigma)},
                   {"weighted_rms", rms0},
                   {"cost", e0.cost},
                   {"evaluations", base_evaluations},
                   {"termination", bfit.termination}};
  j["held_out"] = held_note;
  j["held_out"]["weighted_rms_base"] = any_held ? nlohmann::json(held0) : nlohmann::json(nullptr);
  j["noise"] = {{"scatter_measured", scatter.has_value()},
                {"noise_rms", std::sqrt(std::max(0.0, S.trace()) / static_cast<double>(n))},
                {"noise_rms_after_base_fit", std::sqrt(std::max(0.0, NoiseLeftByBase(J, S)) / static_cast<double>(n))},
                {"note", scatter ? "packing scatter of the data replicates and the simulated tablets pooled (objective.h)"
                                 : "one curve on one tablet: no scatter measured, unit noise assumed"}};
  j["thresholds"] = {{"screen_z", job.screen_z}, {"verdict_z", job.verdict_z}, {"min_shrink", job.min_shrink}};
  j["regions"]["base"] = Localisation(*base, e0);
  if (best) j["regions"]["best"] = Localisation(*best->fitted, best->fitted->Evaluate(best->refit.values));
  nlohmann::json ranking = nlohmann::json::array();
  std::size_t beyond = 0;
  for (std::size_t i : order) {
    const CandidateRun& run = runs[i];
    beyond += run.fitted->asked() + (run.held ? run.held->asked() : 0);
    nlohmann::json r = {{"effect", run.spec->name},
                        {"probe", ValuesJson(run.fitted->space(), run.probe)},
                        {"screen",
                         {{"explained_beyond_base", run.screen.beyond_base},
                          {"fraction", run.screen.fraction},
                          {"noise_mean", run.noise.mean},
                          {"noise_sd", run.noise.sd},
                          {"z", run.screen_z},
                          {"step", run.screen.step.size() ? run.screen.step(0) : 0.0}}}};
    if (!run.note.empty()) r["note"] = run.note;
    if (run.refitted)
      r["refit"] = {{"parameters", ValuesJson(run.fitted->space(), run.refit.values, run.refit.sigma)},
                    {"weighted_rms", run.rms_fitted},
                    {"shrink_fitted", shrink(rms0, run.rms_fitted)},
                    {"weighted_rms_held_out", any_held ? nlohmann::json(run.rms_held) : nlohmann::json(nullptr)},
                    {"shrink_held_out", any_held ? nlohmann::json(shrink(held0, run.rms_held)) : nlohmann::json(nullptr)},
                    {"drop", run.drop},
                    {"drop_z", run.drop_z},
                    {"excess_drop", run.drop - static_cast<double>(run.refit.values.size() - b.size()) * run.noise.mean},
                    {"bic_gain", run.bic_gain},
                    {"evaluations", run.refit.evaluations}};
    ranking.push_back(r);
  }
  if (base_held) beyond += base_held->asked();
  j["ranking"] = ranking;
  j["evaluations"] = {{"base_fit", base_evaluations}, {"beyond_base", beyond}};
  j["ranks"] = farm::Size();

  // The curves for the plots: every condition, fitted and held out.
  std::size_t fitted_c = 0, held_c = 0;
  for (const Prepared& p : conds) {
    GapResult::CurvePlot cp;
    cp.condition = p.name;
    cp.held_out = p.held_out_condition;
    JointObjective& bo = p.held_out_condition ? *base_held : *base;
    const std::size_t c = p.held_out_condition ? held_c++ : fitted_c++;
    CurveObjective& part = bo.part(c);
    const CurveSet& d = part.data();
    const std::vector<double> sb = part.SimulatedMean(part.Evaluate(b));
    std::vector<double> sx;
    if (best) {
      JointObjective& xo = p.held_out_condition ? *best->held : *best->fitted;
      CurveObjective& xp = xo.part(c);
      sx = xp.SimulatedMean(xp.Evaluate(best->refit.values));
    }
    for (std::size_t k = 0; k < d.grid.size(); ++k) {
      cp.dLD.push_back(d.grid[k]);
      cp.data_mean.push_back(d.mean[k] / 1e6);
      cp.data_sd.push_back(d.sd[k] / 1e6);
      cp.base.push_back(sb[k] / 1e6);
      if (best) cp.best.push_back(sx[k] / 1e6);
    }
    result.curves.push_back(std::move(cp));
  }
  return result;
}

ModelMisfit MisfitOfModel(const GapJob& job, const nlohmann::json& effects, const std::vector<double>& base_values) {
  const std::string held_condition = HeldCondition(job);
  if (!effects.is_object()) throw std::invalid_argument("MisfitOfModel: the effects must be a JSON object");
  nlohmann::json held_note;
  std::vector<Prepared> conds = PrepareConditions(job, held_condition, held_note);
  for (Prepared& p : conds)
    for (const auto& [name, values] : effects.items()) p.scenario["effects"][name] = values;
  const std::vector<std::string> items = BaseParameters();
  std::unique_ptr<JointObjective> fitted = MakeObjective(conds, true, nullptr, items, job);
  const Evaluation& e = fitted->Evaluate(base_values);
  ModelMisfit m;
  m.ok = e.ok;
  m.failure = e.failure;
  if (!e.ok) return m;
  m.fitted = Rms(e.residuals);
  if (!held_condition.empty()) {
    std::unique_ptr<JointObjective> held = MakeObjective(conds, false, nullptr, items, job);
    const Evaluation& h = held->Evaluate(base_values);
    if (h.ok) m.held_out = Rms(h.residuals);
  } else if (std::any_of(conds.begin(), conds.end(), [](const Prepared& p) { return !p.held.replicates.empty(); })) {
    m.held_out = HeldReplicateRms(*fitted, conds, base_values);
  }
  return m;
}

// -- gap.md

VerdictChoice ChooseVerdict(const std::vector<RefitOutcome>& outcomes, const GapJob& job) {
  VerdictChoice c;
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    const RefitOutcome& o = outcomes[i];
    if (!o.refitted || o.drop_z < job.verdict_z || !o.held_out_shrinks) continue;
    int& slot = o.shrink_fitted >= job.min_shrink ? c.best : c.small;
    if (slot < 0 || o.excess_drop > outcomes[static_cast<std::size_t>(slot)].excess_drop) slot = static_cast<int>(i);
  }
  return c;
}

std::vector<double> WeakerProbe(const protocol::EffectSpec& spec, const std::vector<double>& probe, std::size_t base_parameters) {
  std::vector<double> weaker = probe;
  bool moved = false;
  std::size_t k = base_parameters;
  for (const protocol::EffectParameter& p : spec.parameters) {
    if (!p.diagnosed) continue;
    if (k >= weaker.size()) throw std::invalid_argument("WeakerProbe: the probe lacks " + spec.name + "." + p.key);
    if (std::isfinite(p.off_value)) weaker[k] = 0.5 * (weaker[k] + p.off_value), moved = true;
    ++k;
  }
  return moved ? weaker : std::vector<double>{};
}

GapVerdictText GapVerdict(const nlohmann::json& g) {
  const nlohmann::json& v = g.at("verdict");
  std::ostringstream body;
  GapVerdictText t;
  if (v.at("effect") == "none") {
    t.headline = "None of the library's effects explains the gap.";
    body << v.value("reason", std::string()) << ". The base fit's weighted RMS misfit is " << Num(g.at("base_fit").at("weighted_rms"))
         << " (packing noise alone would leave about " << Num(g.at("noise").value("noise_rms_after_base_fit", 0.0))
         << " after the base fit); where it lies is in the regions below.";
  } else {
    t.headline = "The likely cause: " + v.at("effect").get<std::string>() + ".";
    body << "With it the weighted RMS misfit shrinks by " << Percent(v.at("shrink_fitted")) << " on the fitted data and by "
         << Percent(v.at("shrink_held_out")) << " on the held-out data; its drop lies " << Num(v.at("drop_z"))
         << " noise sd above what it would explain of packing noise. Fitted parameters (1 sigma):";
    for (const auto& p : v.at("parameters"))
      body << " " << p.at("name").get<std::string>() << " = " << Num(p.at("value"), 4) << " +- " << Num(p.value("sigma", 0.0), 2)
           << " " << p.at("unit").get<std::string>() << ";";
  }
  t.body = body.str();
  return t;
}

std::string GapMarkdown(const nlohmann::json& g) {
  std::ostringstream md;
  const GapVerdictText verdict = GapVerdict(g);
  md << "# Gap diagnosis\n\n**" << verdict.headline << "** " << verdict.body << "\n\n";
  const nlohmann::json& h = g.at("held_out");
  md << "Held out: " << h.at("kind").get<std::string>();
  if (h.contains("condition")) md << " (" << h.at("condition").get<std::string>() << ")";
  if (h.contains("note")) md << ": " << h.at("note").get<std::string>();
  md << ". Base fit: ";
  for (const auto& p : g.at("base_fit").at("parameters"))
    md << p.at("name").get<std::string>() << " = " << Num(p.at("value"), 4) << " +- " << Num(p.value("sigma", 0.0), 2) << " "
       << p.at("unit").get<std::string>() << "; ";
  md << Num(g.at("base_fit").at("evaluations")) << " evaluations, and " << g.at("evaluations").at("beyond_base")
     << " beyond it.\n\n";
  for (const char* which : {"base", "best"}) {
    if (!g.at("regions").contains(which)) continue;
    md << "## Misfit by region, " << (std::string(which) == "base" ? "base fit" : "with the effect") << "\n\n"
       << "| condition | region | dL/D | points | share | rms | mean (+: model above) |\n|---|---|---|---|---|---|---|\n";
    for (const auto& c : g.at("regions").at(which))
      for (const auto& r : c.at("regions"))
        md << "| " << c.at("condition").get<std::string>() << " | " << r.at("region").get<std::string>()
           << (r.at("too_few_points").get<bool>() ? " (too few points)" : "") << " | " << Num(r.at("dLD_from")) << "-"
           << Num(r.at("dLD_to")) << " | " << r.at("points") << " | " << Percent(r.at("share")) << " | " << Num(r.at("rms"))
           << " | " << Num(r.at("mean")) << " |\n";
    md << "\n";
  }
  md << "## Ranking\n\n| effect | explains beyond E_b, sigma_c | noise z | refit: shrink fitted | shrink held out | drop z | note |\n"
     << "|---|---|---|---|---|---|---|\n";
  for (const auto& r : g.at("ranking")) {
    md << "| " << r.at("effect").get<std::string>() << " | " << Percent(r.at("screen").at("fraction")) << " | "
       << Num(r.at("screen").at("z")) << " | ";
    if (r.contains("refit"))
      md << Percent(r.at("refit").at("shrink_fitted")) << " | " << Percent(r.at("refit").at("shrink_held_out")) << " | "
         << Num(r.at("refit").at("drop_z")) << " | ";
    else
      md << "- | - | - | ";
    md << r.value("note", std::string()) << " |\n";
  }
  return md.str();
}

}  // namespace agglofit::calibration::gap
