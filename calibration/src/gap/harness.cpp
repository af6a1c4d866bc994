#include "agglofit/calibration/gap/harness.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>

#include "agglofit/calibration/curve_csv.h"
#include "agglofit/calibration/farm.h"
#include "agglofit/calibration/objective.h"
#include "agglofit/engine/file_publish.h"
#include "agglofit/protocol/bonded_stage.h"
#include "agglofit/protocol/effects/effect.h"

namespace agglofit::calibration::gap {

namespace fs = std::filesystem;

nlohmann::json HarnessScenario() {
  return {{"sample", {{"particles", 1000}}},
          {"compaction", {{"piston_speed_m_s", 4e-3}}},
          {"relaxation", {{"kinetic_energy_ratio", 0.05}, {"min_steps", 500}}},
          {"diametral", {{"platen_speed_m_s", 4e-3}, {"max_dLD", 0.07}, {"stop_fraction_of_peak", 0.0}, {"output_every_dLD", 2e-4}}}};
}

std::vector<std::string> DefaultHarnessEffects() {
  return {"seating", "machine_compliance", "bond_softening", "contact_adhesion", "bond_strength_spread", "platen_friction"};
}

namespace {

constexpr double kTruthEb = 220e6, kTruthSigmaC = 12e6;  // [Pa], the paper's PS fit (Sec. 4.2.2)

void Say(const HarnessJob& job, const std::string& line) {
  if (job.progress) job.progress(line);
}

// A hidden parameter's range: where the effect stands out of the packing scatter of 1,000-particle
// tablets (at half these strengths a seating toe was within it: 1.7 noise sd along its signature)
// yet is not absurd. `relative` ranges multiply the effect's probe value (a machine's visible stiffness depends
// on the tablet's size).
struct HiddenRange {
  std::string key;
  double lo, hi;
  bool log, relative;
};

std::vector<HiddenRange> HiddenRanges(const std::string& effect) {
  if (effect == "seating") return {{"depth_over_D", 0.006, 0.015, true, false}, {"saturation_sigma1_Pa", 3e4, 1e5, true, false}};
  if (effect == "machine_compliance") return {{"stiffness_N_m", 0.33, 1.0, true, true}};
  // Softer than this the peak leaves the window: a ratio of 3.9 kept 1,000-particle tablets rising to
  // dL/D 0.07 at 1.0-1.4 MPa (0.73 MPa without).
  if (effect == "bond_softening") return {{"softening_ratio", 0.5, 2.0, true, false}};
  if (effect == "contact_adhesion") return {{"kc_factor", 2.0, 5.0, false, false}};
  if (effect == "bond_strength_spread") return {{"weibull_modulus", 1.5, 3.0, true, false}};
  if (effect == "platen_friction") return {{"friction", 0.4, 0.8, false, false}};
  if (effect == "bond_size_spread") return {{"area_cv", 0.6, 1.2, false, false}};
  if (effect == "viscous_bonds") return {{"retardation_time_s", 5e-5, 1.5e-4, true, false}};
  if (effect == "pressure_dependent_strength") return {{"exponent", 1.0, 2.0, false, false}};
  throw std::invalid_argument("gap-check has no hidden range for effect '" + effect + "'");
}

nlohmann::json WithBonds(nlohmann::json scenario) {
  protocol::ApplyOverride(scenario, "engine.bond.E_b_Pa=" + nlohmann::json(kTruthEb).dump());
  protocol::ApplyOverride(scenario, "engine.bond.sigma_c_Pa=" + nlohmann::json(kTruthSigmaC).dump());
  protocol::ApplyOverride(scenario, "engine.bond.tau_c_Pa=" + nlohmann::json(kTruthSigmaC).dump());
  return scenario;
}

struct LabPacking {
  std::uint64_t seed;
  protocol::ProtocolCheckpoint state;
  protocol::ProtocolResult baseline;
};

// `count` packings from `first` on, within `span` seeds, whose baseline curve is seated (see the header).
std::vector<LabPacking> LabPackings(const HarnessJob& job, const nlohmann::json& scenario, std::uint64_t first, std::size_t count,
                                    std::uint64_t span) {
  std::vector<LabPacking> out;
  for (std::uint64_t s = first; out.size() < count; ++s) {
    if (s >= first + std::max<std::uint64_t>(span, count + 1))
      throw std::runtime_error("gap-check: only " + std::to_string(out.size()) + " of " + std::to_string(count) +
                               " lab packings from seed " + std::to_string(first) + " on are seated");
    Tablet t;
    try {
      t = PrepareTablet(scenario, s, job.diagnosis.cache);
    } catch (const protocol::ProtocolError& e) {
      Say(job, "lab packing seed " + std::to_string(s) + " failed, skipped: " + e.what());
      continue;
    }
    protocol::ProtocolResult base = protocol::RunBondedStage(t.state, WithBonds(scenario));
    if (!base.diametral.seating_check.Passed()) {
      Say(job, "lab packing seed " + std::to_string(s) + " slid or rolled between the platens, skipped");
      continue;
    }
    out.push_back({s, std::move(t.state), std::move(base)});
  }
  return out;
}

void WriteCurve(const std::string& path, const protocol::ProtocolResult& r, const std::string& what) {
  std::ostringstream s;
  s.precision(9);
  s << "# gap-check case curve made by agglofit: a simulation, not a measurement (" << what << ")\n";
  WriteCurveRows(s, r.diametral.curve, TwinCurveColumns());
  std::ofstream(path) << s.str();
}

bool CaseDone(const std::string& dir) { return fs::exists(dir + "/truth.json"); }

constexpr const char* kCaseLog = "evaluations.jsonl";

Curve AsCurve(const protocol::ProtocolResult& r) {
  Curve c;
  for (const protocol::CurveRow& row : r.diametral.curve) {
    c.dLD.push_back(row.dLD);
    c.sigma1.push_back(row.sigma1);
  }
  return c;
}

// A made case's lab packings under one test condition (`condition.name` empty: the single one).
struct LabCondition {
  Condition condition;
  nlohmann::json scenario;
  std::vector<LabPacking> lab;
};

// The case's curves, one per lab packing and condition ("replicate_k.csv", or "<condition>_replicate_k.csv"
// with a conditions.json), its scenario and its truth, published as one folder.
void MakeCase(const HarnessJob& job, const std::string& dir, const std::string& effect, const nlohmann::json& values,
              const std::vector<LabCondition>& conditions) {
  const std::string tmp = dir + ".partial";
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  const bool several = !conditions.front().condition.name.empty();
  nlohmann::json listed = nlohmann::json::array(), seeds = several ? nlohmann::json::object() : nlohmann::json::array();
  std::vector<std::vector<Curve>> with, without;  // of the fitted conditions, for the visibility
  for (const LabCondition& c : conditions) {
    const bool fitted = !several || c.condition.name != (job.held_out.empty() ? conditions.back().condition.name : job.held_out);
    if (fitted) with.emplace_back(), without.emplace_back();
    nlohmann::json run = WithBonds(c.scenario);
    if (effect != "none") run["effects"][effect] = values;
    nlohmann::json curves = nlohmann::json::array(), used = nlohmann::json::array();
    for (std::size_t r = 0; r < c.lab.size(); ++r) {
      const protocol::ProtocolResult res = effect == "none" ? c.lab[r].baseline : protocol::RunBondedStage(c.lab[r].state, run);
      const std::string file = (several ? c.condition.name + "_" : std::string()) + "replicate_" + std::to_string(r + 1) + ".csv";
      WriteCurve(tmp + "/" + file, res,
                 (several ? "condition " + c.condition.name + ", " : std::string()) + "packing seed " + std::to_string(c.lab[r].seed) +
                     "; the truth is in truth.json");
      curves.push_back(file);
      used.push_back(c.lab[r].seed);
      if (fitted) with.back().push_back(AsCurve(res)), without.back().push_back(AsCurve(c.lab[r].baseline));
    }
    if (several) {
      listed.push_back({{"name", c.condition.name}, {"set", c.condition.set}, {"curves", curves}});
      seeds[c.condition.name] = used;
    } else {
      seeds = used;
    }
  }
  if (several) {
    nlohmann::json file = {{"conditions", listed}};
    if (!job.held_out.empty()) file["held_out"] = job.held_out;
    std::ofstream(tmp + "/conditions.json") << file.dump(2) << '\n';
  }
  std::ofstream(tmp + "/scenario.json") << job.diagnosis.scenario.dump(2) << '\n';
  nlohmann::json truth = {{"effect", effect},
                          {"parameters", values},
                          {"base", {{"E_b_MPa", kTruthEb / 1e6}, {"sigma_c_MPa", kTruthSigmaC / 1e6}}},
                          {"packing_seeds", seeds}};
  if (effect != "none") {
    const std::size_t R = conditions.front().lab.size();
    const std::size_t fitted = several ? R : R - HeldReplicates(R).size();
    const Visibility v = EffectVisibility(with, without, fitted, job.diagnosis.grid_points);
    truth["visibility"] = {{"shift", v.shift}, {"noise", v.noise}, {"ratio", v.ratio}};
  }
  std::ofstream(tmp + "/truth.json") << truth.dump(2) << '\n';
  fs::remove_all(dir);
  fs::rename(tmp, dir);
}

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

nlohmann::json Binary(const std::string& bytes) { return nlohmann::json::binary(std::vector<std::uint8_t>(bytes.begin(), bytes.end())); }

std::string FromBinary(const nlohmann::json& j) {
  const std::vector<std::uint8_t>& b = j.get_binary();
  return {b.begin(), b.end()};
}

// A case folder's files (it has no subfolders), name -> bytes, and back.
nlohmann::json FolderBytes(const std::string& dir) {
  nlohmann::json files = nlohmann::json::object();
  for (const auto& f : fs::directory_iterator(dir))
    if (f.is_regular_file()) files[f.path().filename().string()] = Binary(ReadBytes(f.path()));
  return files;
}

void WriteFolderBytes(const std::string& dir, const nlohmann::json& files) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const auto& [name, bytes] : files.items()) {
    const std::string b = FromBinary(bytes);
    std::ofstream(dir + "/" + name, std::ios::binary).write(b.data(), static_cast<std::streamsize>(b.size()));
  }
}

// Over several ranks: rank 0's case folder, file by file, copied into this rank's (a scratch folder),
// so that every rank diagnoses the same cases whether rank 0 made them now or found them made.
void ShareCase(const std::string& dir) {
  if (farm::Size() == 1) return;
  const std::vector<std::uint8_t> sent = farm::IsRoot() ? nlohmann::json::to_cbor(FolderBytes(dir)) : std::vector<std::uint8_t>{};
  const std::string got = farm::Broadcast(std::string(sent.begin(), sent.end()));
  if (!farm::IsRoot()) WriteFolderBytes(dir, nlohmann::json::from_cbor(got.begin(), got.end()));
}

// A case of the harness: its folder's name and, for a case the harness makes, what it withholds.
struct CaseSpec {
  std::string name;
  std::string effect;  // an effect, "none", or empty: a case folder found, not one the harness makes
  std::size_t strength = 0;
  std::size_t index = 0;  // its lab packings are drawn from lab_first_seed + seeds_per_case x index on
};

std::vector<CaseSpec> MadeSpecs(const HarnessJob& job) {
  const std::vector<std::string> effects = job.effects.empty() ? DefaultHarnessEffects() : job.effects;
  std::vector<CaseSpec> out;
  for (const std::string& e : effects)
    for (std::size_t s = 0; s < job.strengths; ++s) out.push_back({e + "_" + std::to_string(s + 1), e, s, out.size()});
  for (std::size_t n = 0; n < job.null_cases; ++n) out.push_back({"none_" + std::to_string(n + 1), "none", 0, out.size()});
  return out;
}

// The lab data of a case at its hidden strength, in `case_dir` (see the header).
void MakeCaseFolder(const HarnessJob& job, const std::string& case_dir, const CaseSpec& c) {
  Say(job, "making case " + c.name);
  const std::vector<Condition> given = job.conditions.empty() ? std::vector<Condition>{Condition{}} : job.conditions;
  const std::uint64_t span = job.seeds_per_case / given.size();
  std::vector<LabCondition> conditions;
  for (std::size_t k = 0; k < given.size(); ++k) {
    LabCondition lc{given[k], ConditionScenario(job.diagnosis.scenario, given[k]), {}};
    lc.lab = LabPackings(job, lc.scenario, job.lab_first_seed + job.seeds_per_case * c.index + span * k, job.replicates, span);
    conditions.push_back(std::move(lc));
  }
  const std::vector<LabPacking>& lab = conditions.front().lab;
  nlohmann::json values = nlohmann::json::object();
  if (c.effect != "none") {
    const protocol::EffectSpec* spec = protocol::FindEffect(c.effect);
    if (!spec) throw std::invalid_argument("gap-check: unknown effect '" + c.effect + "'");
    // The probe of the baseline data, for ranges relative to it.
    protocol::ProbeContext ctx;
    double peak = 0.0, at = 0.0;
    for (const LabPacking& p : lab) {
      const protocol::CurveRow& row = p.baseline.diametral.curve[p.baseline.diametral.peak_row];
      peak += row.sigma1 / static_cast<double>(lab.size());
      at += row.dLD / static_cast<double>(lab.size());
    }
    ctx.peak_sigma1_Pa = peak;
    ctx.peak_dLD = at;
    ctx.diameter_m = 2.0 * lab.front().baseline.record.tablet_radius;
    ctx.thickness_m = lab.front().baseline.record.tablet_thickness;
    const protocol::EffectValues probe = protocol::ProbeValues(*spec, ctx);
    std::mt19937_64 rng(job.seed * 1000003ULL + c.index + 1);
    std::uniform_real_distribution<double> u01;
    for (const HiddenRange& h : HiddenRanges(c.effect)) {
      // Strength k of n in the k-th slice of the range.
      const double u = (static_cast<double>(c.strength) + u01(rng)) / static_cast<double>(job.strengths);
      double v = h.log ? h.lo * std::pow(h.hi / h.lo, u) : h.lo + (h.hi - h.lo) * u;
      if (h.relative) v *= probe.at(h.key);
      values[h.key] = v;
    }
  }
  MakeCase(job, case_dir, c.effect, values, conditions);
}

// On every rank together: rank 0's folder decides, the ranks make a case together (its runs spread),
// and rank 0's folder is copied to the others.
void MakeTogether(const HarnessJob& job, const std::string& case_dir, const CaseSpec& c) {
  if (farm::Broadcast(CaseDone(case_dir) ? "1" : "0") == "0") MakeCaseFolder(job, case_dir, c);
  ShareCase(case_dir);
}

}  // namespace

Visibility EffectVisibility(const std::vector<std::vector<Curve>>& with, const std::vector<std::vector<Curve>>& without,
                            std::size_t fitted_replicates, std::size_t grid_points) {
  if (with.size() != without.size() || with.empty() || fitted_replicates == 0)
    throw std::invalid_argument("EffectVisibility: paired curves of at least one condition and a replicate count expected");
  double sum = 0.0;
  std::size_t points = 0;
  for (std::size_t c = 0; c < with.size(); ++c) {
    if (with[c].size() != without[c].size() || with[c].empty())
      throw std::invalid_argument("EffectVisibility: condition " + std::to_string(c) + " needs as many curves without the effect as with it");
    const CurveSet on = Resample(with[c], grid_points);
    const double floor = 0.02 * *std::max_element(on.mean.begin(), on.mean.end());
    for (std::size_t k = 0; k < on.grid.size(); ++k) {
      double d = 0.0;
      for (std::size_t r = 0; r < with[c].size(); ++r)
        d += (on.on_grid[r][k] - Interpolate(without[c][r].dLD, without[c][r].sigma1, on.grid[k])) / static_cast<double>(with[c].size());
      const double z = d / std::max(on.sd[k], floor);
      sum += z * z;
      ++points;
    }
  }
  Visibility v;
  v.shift = std::sqrt(sum / static_cast<double>(points));
  v.noise = std::sqrt(2.0 / static_cast<double>(fitted_replicates));
  v.ratio = v.shift / v.noise;
  return v;
}

void MakeCases(const HarnessJob& job, const std::string& dir) {
  fs::create_directories(dir);
  for (const CaseSpec& c : MadeSpecs(job)) MakeTogether(job, dir + "/" + c.name, c);
}

namespace {

nlohmann::json ReadTruth(const std::string& path) {
  if (!fs::exists(path)) throw std::invalid_argument(path + ": a case needs its truth.json (the scorer's truth)");
  const nlohmann::json t = ReadGapJson(path);
  if (!t.is_object() || !t.contains("effect") || !t["effect"].is_string())
    throw std::invalid_argument(path + ": $.effect: expected \"<registry name>\", \"none\" or \"unknown\"");
  const std::string e = t["effect"];
  if (e != "none" && e != "unknown" && !protocol::FindEffect(e))
    throw std::invalid_argument(path + ": $.effect: '" + e + "' is no effect of the library");
  if (t.contains("parameters") && !t["parameters"].is_object())
    throw std::invalid_argument(path + ": $.parameters: expected an object of the effect's parameters");
  if (t.contains("base") && !(t["base"].is_object() && t["base"].contains("E_b_MPa") && t["base"]["E_b_MPa"].is_number() &&
                              t["base"].contains("sigma_c_MPa") && t["base"]["sigma_c_MPa"].is_number()))
    throw std::invalid_argument(path + ": $.base: expected {\"E_b_MPa\": number, \"sigma_c_MPa\": number} (the bonds that made the case)");
  if (t.contains("visibility") && !(t["visibility"].is_object() && t["visibility"].contains("ratio") && t["visibility"]["ratio"].is_number()))
    throw std::invalid_argument(path + ": $.visibility: expected {\"ratio\": number, ...} (how far the effect moves the curves)");
  return t;
}

// The truth effect's refit in the ranking, or null.
const nlohmann::json* RefitOf(const nlohmann::json& gap, const std::string& effect) {
  for (const auto& r : gap.at("ranking"))
    if (r.at("effect") == effect && r.contains("refit")) return &r.at("refit");
  return nullptr;
}

// What the model that made the case leaves of the gap, evaluated on the diagnosis's data and tablets
// (MisfitOfModel), beside the base fit's misfit: the shrink the true model itself reaches.
nlohmann::json TruthModelRow(const GapJob& g, const nlohmann::json& truth, const nlohmann::json& gap) {
  const std::string effect = truth["effect"];
  nlohmann::json effects = nlohmann::json::object();
  if (effect != "none") effects[effect] = truth.value("parameters", nlohmann::json::object());
  const ModelMisfit m = MisfitOfModel(g, effects, {truth["base"]["E_b_MPa"].get<double>(), truth["base"]["sigma_c_MPa"].get<double>()});
  if (!m.ok) return {{"failure", m.failure}};
  const double base = gap.at("base_fit").at("weighted_rms");
  nlohmann::json row = {{"weighted_rms", m.fitted}, {"shrink_fitted", base > 0.0 ? 1.0 - m.fitted / base : 0.0}};
  const nlohmann::json& held = gap.at("held_out").at("weighted_rms_base");
  if (m.held_out && held.is_number() && held.get<double>() > 0.0) {
    row["weighted_rms_held_out"] = *m.held_out;
    row["shrink_held_out"] = 1.0 - *m.held_out / held.get<double>();
  }
  return row;
}

struct Scored {
  nlohmann::json row;  // of gap_check.json
  GapResult result;
};

// Diagnoses the case folder `c` blind, its log at `log_path`, and scores it. `named` is the folder the
// outputs name its curves by: `c` itself, or the folder of rank 0 that `c` is a copy of.
Scored DiagnoseCase(const HarnessJob& job, const fs::path& c, const std::string& log_path, const std::string& named) {
  const std::string name = c.filename().string();
  const nlohmann::json truth = ReadTruth((c / "truth.json").string());
  std::vector<std::string> curves;
  for (const auto& f : fs::directory_iterator(c))
    if (f.path().extension() == ".csv") curves.push_back(f.path().string());
  std::sort(curves.begin(), curves.end());
  if (curves.empty()) throw std::invalid_argument(c.string() + ": a case folder needs its curves (*.csv)");
  GapJob g = job.diagnosis;
  if (fs::exists(c / "scenario.json")) g.scenario = ReadGapJson((c / "scenario.json").string());
  if (fs::exists(c / "conditions.json")) {
    const ConditionsFile f = ReadConditions((c / "conditions.json").string(), curves);
    g.conditions = f.conditions;
    g.held_out = f.held_out;
  } else {
    g.conditions = {Condition{"all", nlohmann::json::object(), curves}};
  }
  if (named != c.string())
    for (const std::string& f : curves) g.curve_names[f] = (fs::path(named) / fs::path(f).filename()).string();
  g.log_path = log_path;
  g.progress = [&](const std::string& line) { Say(job, name + ": " + line); };
  const auto c0 = std::chrono::steady_clock::now();
  Scored s{{}, RunGap(g)};
  const GapResult& r = s.result;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
  const std::string effect = truth["effect"];
  const std::string verdict = r.json.at("verdict").at("effect");
  nlohmann::json row = {{"case", name}, {"truth", effect}, {"verdict", verdict}, {"seconds", seconds},
                        {"evaluations_base", r.json.at("evaluations").at("base_fit")},
                        {"evaluations_beyond_base", r.json.at("evaluations").at("beyond_base")}};
  if (effect != "unknown") row["correct"] = verdict == effect;
  if (truth.contains("visibility")) row["visibility"] = truth["visibility"].at("ratio");
  if (truth.contains("base") && effect != "unknown") row["truth_model"] = TruthModelRow(g, truth, r.json);
  if (effect != "none" && effect != "unknown") {
    if (const nlohmann::json* refit = RefitOf(r.json, effect)) {
      row["shrink_fitted"] = refit->at("shrink_fitted");
      row["shrink_held_out"] = refit->at("shrink_held_out");
      nlohmann::json rec = nlohmann::json::array();
      bool within = true;
      for (const auto& p : refit->at("parameters")) {
        const std::string pname = p.at("name");
        const std::string prefix = effect + ".";
        if (pname.rfind(prefix, 0) != 0) continue;
        const std::string key = pname.substr(prefix.size());
        if (!truth.contains("parameters") || !truth["parameters"].contains(key)) continue;
        const double tv = truth["parameters"][key], v = p.at("value"), sd = p.value("sigma", 0.0);
        const bool ok = std::abs(v - tv) <= 2.0 * sd;
        within = within && ok;
        rec.push_back({{"parameter", key}, {"truth", tv}, {"value", v}, {"sigma", sd}, {"within_2_sigma", ok}});
      }
      row["recovered"] = rec;
      row["recovered_within_2_sigma"] = within;
    } else {
      row["note"] = "the true effect was not refitted (screened out)";
    }
  }
  s.row = std::move(row);
  return s;
}

// Totals against the targets of the issue.
void AddTotals(nlohmann::json& score, std::chrono::steady_clock::time_point t0) {
  std::size_t effect_cases = 0, correct = 0, visible = 0, visible_correct = 0, null_cases = 0, null_correct = 0, shrink70 = 0, held50 = 0, recovered = 0, refitted = 0;
  std::size_t most_beyond = 0, truth_rows = 0, truth70 = 0, truth50 = 0;
  for (const auto& row : score["cases"]) {
    most_beyond = std::max<std::size_t>(most_beyond, row.at("evaluations_beyond_base").get<std::size_t>());
    if (row.at("truth") == "unknown") continue;
    if (row.at("truth") != "none" && row.contains("truth_model") && row.at("truth_model").contains("shrink_fitted")) {
      const nlohmann::json& t = row.at("truth_model");
      ++truth_rows;
      truth70 += t.at("shrink_fitted").get<double>() >= 0.7;
      truth50 += t.value("shrink_held_out", 0.0) >= 0.5;
    }
    if (row.at("truth") == "none") {
      ++null_cases;
      null_correct += row.at("correct").get<bool>();
      continue;
    }
    ++effect_cases;
    correct += row.at("correct").get<bool>();
    if (row.contains("visibility") && row.at("visibility").get<double>() >= 1.0) {
      ++visible;
      visible_correct += row.at("correct").get<bool>();
    }
    if (row.contains("shrink_fitted")) {
      ++refitted;
      shrink70 += row.at("shrink_fitted").get<double>() >= 0.7;
      held50 += row.at("shrink_held_out").is_number() && row.at("shrink_held_out").get<double>() >= 0.5;
      recovered += row.value("recovered_within_2_sigma", false);
    }
  }
  score["totals"] = {{"effect_cases", effect_cases}, {"top1_correct", correct}, {"visible_cases", visible},
                     {"top1_correct_visible", visible_correct}, {"null_cases", null_cases},
                     {"none_correct", null_correct}, {"true_effect_refitted", refitted},
                     {"shrink_fitted_at_least_70pc", shrink70}, {"shrink_held_out_at_least_50pc", held50},
                     {"recovered_within_2_sigma", recovered}, {"truth_model_cases", truth_rows},
                     {"truth_model_shrink_fitted_at_least_70pc", truth70}, {"truth_model_shrink_held_out_at_least_50pc", truth50},
                     {"most_evaluations_beyond_base", most_beyond},
                     {"wall_seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()}};
}

}  // namespace

nlohmann::json ScoreCases(const HarnessJob& job, const std::string& dir,
                          const std::function<void(const std::string&, const GapResult&)>& on_case) {
  std::vector<fs::path> cases;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_directory() && entry.path().extension() != ".partial") cases.push_back(entry.path());
  std::sort(cases.begin(), cases.end());
  if (cases.empty()) throw std::invalid_argument(dir + ": no case folders");
  nlohmann::json score = {{"cases", nlohmann::json::array()}, {"ranks", farm::Size()}};
  const auto t0 = std::chrono::steady_clock::now();
  for (const fs::path& c : cases) {
    const std::string name = c.filename().string(), out = job.out + "/" + name;
    if (farm::IsRoot()) fs::create_directories(out);  // the other ranks write nothing there
    const Scored s = DiagnoseCase(job, c, out + "/" + kCaseLog, c.string());
    if (on_case) on_case(name, s.result);
    score["cases"].push_back(s.row);
  }
  AddTotals(score, t0);
  return score;
}

namespace {

// Where RunHarness works on this rank: rank 0's output folder, or another rank's in its scratch.
struct Workspace {
  const HarnessJob& job;
  engine::OutputFolder& folder;
  std::string cases_dir;  // this rank's
  std::string named_dir;  // rank 0's: what the outputs call it
  bool make;              // cases_dir is the folder's cases/, made by the harness
  const CaseWriter& write;
};

// The case list, by name: the cases to make and the case folders rank 0 has; rank 0's, on every rank.
// "done": rank 0 has the case's gap.json (its diagnosis finished before a kill).
std::vector<std::pair<CaseSpec, bool>> CaseList(const Workspace& ws) {
  nlohmann::json list = nlohmann::json::array();
  if (farm::IsRoot()) {
    std::map<std::string, CaseSpec> by_name;
    if (ws.make)
      for (const CaseSpec& c : MadeSpecs(ws.job)) by_name[c.name] = c;
    for (const auto& entry : fs::directory_iterator(ws.cases_dir))
      if (entry.is_directory() && entry.path().extension() != ".partial")
        by_name.emplace(entry.path().filename().string(), CaseSpec{entry.path().filename().string(), "", 0, 0});
    for (const auto& [name, c] : by_name) {
      const bool ready = c.effect.empty() || CaseDone((fs::path(ws.cases_dir) / name).string());
      list.push_back({{"name", name}, {"effect", c.effect}, {"strength", c.strength}, {"index", c.index},
                      {"done", ready && fs::exists(fs::path(ws.folder.dir()) / name / "gap.json")}});
    }
  }
  list = nlohmann::json::parse(farm::Broadcast(list.dump()));
  std::vector<std::pair<CaseSpec, bool>> out;
  for (const auto& j : list)
    out.push_back({{j.at("name").get<std::string>(), j.at("effect").get<std::string>(), j.at("strength").get<std::size_t>(),
                    j.at("index").get<std::size_t>()},
                   j.at("done").get<bool>()});
  if (out.empty()) throw std::invalid_argument(ws.named_dir + ": no case folders");
  return out;
}

// Case `c` on this rank alone (farm::Local), as a one-rank run makes and diagnoses it. On a rank other
// than 0 it works on `from_root` (rank 0's copy of the case folder and of its log, if it has them),
// with its tablets in its scratch, and returns with the row what rank 0 files: the case folder if made
// here, every output file, the tablets prepared here and the progress lines.
std::string RunHere(const Workspace& ws, const CaseSpec& c, const nlohmann::json& from_root) {
  const bool root = farm::IsRoot();
  HarnessJob job = ws.job;
  std::vector<std::string> lines;
  std::vector<std::string> tablets_before;
  const fs::path case_dir = fs::path(ws.cases_dir) / c.name;
  const std::string sub = c.name + "/", log = ws.folder.Path(sub + kCaseLog);
  if (!root) {
    job.diagnosis.cache = farm::ScratchDir() + "/tablets";
    tablets_before = CachedTabletEntries(job.diagnosis.cache);
    job.progress = [&lines](const std::string& line) { lines.push_back(line); };
    if (from_root.contains("case")) WriteFolderBytes(case_dir.string(), from_root.at("case"));
    else if (ws.make) fs::remove_all(case_dir);
    fs::remove(log);
    if (from_root.contains("log")) engine::PublishFile(log, FromBinary(from_root.at("log")));
  }
  const farm::Local alone;
  const bool made_here = ws.make && !c.effect.empty() && !CaseDone(case_dir.string());
  if (made_here) MakeCaseFolder(job, case_dir.string(), c);
  const Scored s = DiagnoseCase(job, case_dir, log, (fs::path(ws.named_dir) / c.name).string());
  ws.folder.Record(sub + kCaseLog);
  ws.write(ws.folder, sub, s.result);
  nlohmann::json out = {{"row", s.row}};
  if (!root) {
    out["lines"] = lines;
    if (made_here) out["case"] = FolderBytes(case_dir.string());
    nlohmann::json outputs = nlohmann::json::array();
    const fs::path dir = fs::path(ws.folder.dir()) / c.name;
    for (const auto& f : fs::recursive_directory_iterator(dir))
      if (f.is_regular_file()) {
        const std::string rel = fs::relative(f.path(), dir).string();
        outputs.push_back({{"name", rel}, {"bytes", Binary(ReadBytes(f.path()))}, {"recorded", ws.folder.Recorded(sub + rel)}});
      }
    out["outputs"] = outputs;
    nlohmann::json tablets = nlohmann::json::array();
    for (const std::string& e : CachedTabletEntries(job.diagnosis.cache))
      if (!std::binary_search(tablets_before.begin(), tablets_before.end(), e)) {
        const CachedTablet t = ReadCachedTablet(job.diagnosis.cache, e);
        tablets.push_back({{"entry", t.entry}, {"checkpoint", Binary(t.checkpoint)}, {"key", Binary(t.key)}});
      }
    out["tablets"] = tablets;
  }
  const std::vector<std::uint8_t> cbor = nlohmann::json::to_cbor(out);
  return {cbor.begin(), cbor.end()};
}

// On rank 0: what rank `rank` sent of case `c`, filed as a one-rank run writes it: its progress, the
// tablets into the cache, the case folder (whole, as MakeCase publishes it), the outputs, gap.json
// last (the mark of a finished case).
void FileCase(const Workspace& ws, const CaseSpec& c, const nlohmann::json& got, int rank) {
  for (const auto& line : got.at("lines")) Say(ws.job, "rank " + std::to_string(rank) + ": " + line.get<std::string>());
  for (const auto& t : got.at("tablets"))
    FileTablet(ws.job.diagnosis.cache, {t.at("entry"), FromBinary(t.at("checkpoint")), FromBinary(t.at("key"))});
  if (got.contains("case")) {
    const std::string dir = (fs::path(ws.cases_dir) / c.name).string(), tmp = dir + ".partial";
    WriteFolderBytes(tmp, got.at("case"));
    fs::remove_all(dir);
    fs::rename(tmp, dir);
  }
  std::vector<const nlohmann::json*> outputs;
  for (const auto& o : got.at("outputs")) outputs.push_back(&o);
  std::stable_partition(outputs.begin(), outputs.end(), [](const nlohmann::json* o) { return o->at("name") != "gap.json"; });
  for (const nlohmann::json* o : outputs) {
    const std::string name = c.name + "/" + o->at("name").get<std::string>();
    engine::PublishFile(ws.folder.Path(name), FromBinary(o->at("bytes")));
    if (o->at("recorded").get<bool>()) ws.folder.Record(name);
  }
}

// The cases `which` (indices of `cases`), case which[i] on rank owner[i] alone; their rows into `rows`.
void RunRound(const Workspace& ws, const std::vector<std::pair<CaseSpec, bool>>& cases, const std::vector<std::size_t>& which,
              const std::vector<int>& owner, std::vector<nlohmann::json>& rows, const std::string& what) {
  nlohmann::json from_root = nlohmann::json::object();
  if (farm::IsRoot())
    for (std::size_t i = 0; i < which.size(); ++i) {
      if (owner[i] == 0) continue;
      const std::string& name = cases[which[i]].first.name;
      const fs::path case_dir = fs::path(ws.cases_dir) / name, log = fs::path(ws.folder.dir()) / name / kCaseLog;
      nlohmann::json& f = from_root[name] = nlohmann::json::object();
      if (ws.make && CaseDone(case_dir.string())) f["case"] = FolderBytes(case_dir.string());
      if (fs::exists(log)) f["log"] = Binary(ReadBytes(log));
    }
  const std::vector<std::uint8_t> sent = farm::IsRoot() ? nlohmann::json::to_cbor(from_root) : std::vector<std::uint8_t>{};
  const std::string bytes = farm::Broadcast(std::string(sent.begin(), sent.end()));
  from_root = nlohmann::json::from_cbor(bytes.begin(), bytes.end());
  const farm::Runner run = [&](const std::vector<std::size_t>& mine) {
    std::vector<std::string> out;
    for (std::size_t i : mine) {
      const CaseSpec& c = cases[which[i]].first;
      out.push_back(RunHere(ws, c, from_root.value(c.name, nlohmann::json::object())));
    }
    return out;
  };
  const std::vector<std::string> got = farm::Spread(owner, run, what);
  for (std::size_t i = 0; i < which.size(); ++i) {
    const nlohmann::json r = nlohmann::json::from_cbor(got[i].begin(), got[i].end());
    rows[which[i]] = r.at("row");
    if (farm::IsRoot() && owner[i] != 0) FileCase(ws, cases[which[i]].first, r, owner[i]);
  }
}

// Case `c` on every rank together, its runs spread over them.
nlohmann::json RunTogether(const Workspace& ws, const CaseSpec& c) {
  const std::string case_dir = (fs::path(ws.cases_dir) / c.name).string();
  if (ws.make && !c.effect.empty()) MakeTogether(ws.job, case_dir, c);
  else if (ws.make) ShareCase(case_dir);  // a case folder rank 0 found: the others get its copy
  const std::string sub = c.name + "/";
  const Scored s = DiagnoseCase(ws.job, case_dir, ws.folder.Path(sub + kCaseLog), (fs::path(ws.named_dir) / c.name).string());
  ws.folder.Record(sub + kCaseLog);
  ws.write(ws.folder, sub, s.result);
  return s.row;
}

std::string Cases(std::size_t n) { return std::to_string(n) + (n == 1 ? " case" : " cases"); }

}  // namespace

nlohmann::json RunHarness(const HarnessJob& job, engine::OutputFolder& folder, const std::string& given, const CaseWriter& write) {
  const bool make = given.empty();
  const std::string cases_dir = make ? folder.Path("cases") : given;
  if (make) {
    fs::create_directories(cases_dir);
    folder.Record("cases/");
  }
  const Workspace ws{job, folder, cases_dir, farm::Broadcast(cases_dir), make, write};
  const std::vector<std::pair<CaseSpec, bool>> cases = CaseList(ws);
  std::vector<std::size_t> done, pending;
  for (std::size_t i = 0; i < cases.size(); ++i) (cases[i].second ? done : pending).push_back(i);
  std::vector<nlohmann::json> rows(cases.size());
  const auto t0 = std::chrono::steady_clock::now();
  // Finished before a kill: scored again from their logs and rank 0's cache, with no new run.
  if (!done.empty()) {
    Say(job, Cases(done.size()) + " diagnosed before (their gap.json is there): scored again from their logs");
    RunRound(ws, cases, done, std::vector<int>(done.size(), 0), rows, "finished gap-check cases, scored again on rank 0");
  }
  const std::size_t K = static_cast<std::size_t>(farm::Size());
  const std::size_t alone = pending.size() / K * K;  // in rounds of one case per rank
  if (K > 1 && !pending.empty()) {
    if (alone == 0)
      Say(job, Cases(pending.size()) + " to diagnose on " + std::to_string(K) +
                   " ranks: fewer cases than ranks, so they run one after the other, each one's runs spread over the ranks");
    else
      Say(job, Cases(pending.size()) + " to diagnose on " + std::to_string(K) + " ranks: one case per rank, in " +
                   std::to_string(alone / K) + " round(s) of " + std::to_string(K) +
                   (alone < pending.size() ? "; the last " + Cases(pending.size() - alone) +
                                                 " one after the other, each one's runs spread over the ranks"
                                           : std::string()));
  }
  for (std::size_t at = 0; at < alone; at += K) {
    const auto first = pending.begin() + static_cast<std::ptrdiff_t>(at);
    RunRound(ws, cases, std::vector<std::size_t>(first, first + static_cast<std::ptrdiff_t>(K)), farm::RoundRobin(K), rows,
             "gap-check cases of a round");
  }
  for (std::size_t at = alone; at < pending.size(); ++at) rows[pending[at]] = RunTogether(ws, cases[pending[at]].first);
  nlohmann::json score = {{"cases", rows}, {"ranks", farm::Size()}};
  AddTotals(score, t0);
  return score;
}

std::string HarnessMarkdown(const nlohmann::json& score) {
  std::ostringstream md;
  auto pct = [](const nlohmann::json& row, const char* key) {
    if (!row.contains(key) || !row.at(key).is_number()) return std::string("-");
    std::ostringstream s;
    s.precision(3);
    s << 100.0 * row.at(key).get<double>() << " %";
    return s.str();
  };
  md << "| case | truth | visibility | verdict | correct | shrink fitted | shrink held out | the true model's shrink: fitted / held out | "
        "parameter: truth / fitted +- 1 sigma | evaluations (base + beyond) | wall s |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& row : score.at("cases")) {
    std::ostringstream rec;
    rec.precision(3);
    if (row.contains("recovered"))
      for (const auto& p : row.at("recovered"))
        rec << p.at("parameter").get<std::string>() << ": " << p.at("truth").get<double>() << " / " << p.at("value").get<double>()
            << " +- " << p.at("sigma").get<double>() << (p.at("within_2_sigma").get<bool>() ? " (ok) " : " (off) ");
    if (row.contains("note")) rec << row.at("note").get<std::string>();
    std::ostringstream vis;
    vis.precision(2);
    if (row.contains("visibility")) vis << row.at("visibility").get<double>();
    else vis << "-";
    std::ostringstream truth_model;
    if (!row.contains("truth_model")) truth_model << "-";
    else if (row.at("truth_model").contains("failure")) truth_model << "its runs failed";
    else truth_model << pct(row.at("truth_model"), "shrink_fitted") << " / " << pct(row.at("truth_model"), "shrink_held_out");
    md << "| " << row.at("case").get<std::string>() << " | " << row.at("truth").get<std::string>() << " | " << vis.str() << " | "
       << row.at("verdict").get<std::string>() << " | " << (row.contains("correct") ? (row.at("correct").get<bool>() ? "yes" : "no") : "-")
       << " | " << pct(row, "shrink_fitted") << " | " << pct(row, "shrink_held_out") << " | " << truth_model.str() << " | " << rec.str() << " | "
       << row.at("evaluations_base") << " + " << row.at("evaluations_beyond_base") << " | "
       << static_cast<long>(std::lround(row.at("seconds").get<double>())) << " |\n";
  }
  const nlohmann::json& t = score.at("totals");
  md << "\nTop-1 attribution " << t.at("top1_correct") << " of " << t.at("effect_cases") << " (target: 10 of 12); \"none\" "
     << t.at("none_correct") << " of " << t.at("null_cases") << " (target: 3 of 4). Of the " << t.at("visible_cases")
     << " effect cases whose hidden effect moves the curves by at least the packing noise (visibility >= 1), "
     << t.at("top1_correct_visible") << " named. Of the " << t.at("true_effect_refitted")
     << " cases whose true effect was refitted: fitted gap shrinks by >= 70 % in " << t.at("shrink_fitted_at_least_70pc")
     << ", held-out gap by >= 50 % in " << t.at("shrink_held_out_at_least_50pc") << ", parameters within 2 sigma in "
     << t.at("recovered_within_2_sigma") << ". The model that made the data, evaluated without a fit on the diagnosis's tablets, "
     << "shrinks the fitted gap by >= 70 % in " << t.value("truth_model_shrink_fitted_at_least_70pc", 0) << " and the held-out gap by >= 50 % in "
     << t.value("truth_model_shrink_held_out_at_least_50pc", 0) << " of the " << t.value("truth_model_cases", 0)
     << " effect cases where it was evaluated. At most " << t.at("most_evaluations_beyond_base")
     << " evaluations beyond the base fit (target: 60). Wall time " << static_cast<long>(std::lround(t.at("wall_seconds").get<double>()))
     << " s.\n";
  return md.str();
}

}  // namespace agglofit::calibration::gap
