#include "agglofit/calibration/gap/harness.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <stdexcept>

#include "agglofit/calibration/curve_csv.h"
#include "agglofit/calibration/farm.h"
#include "agglofit/calibration/objective.h"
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

bool Seated(const protocol::ProtocolResult& r) {
  return r.diametral.seating_check.force_imbalance <= 0.1 && r.diametral.seating_check.pre_peak_drop <= 0.1;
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

// `count` packings from `first` on whose baseline curve is seated (see the header).
std::vector<LabPacking> LabPackings(const HarnessJob& job, const nlohmann::json& scenario, std::uint64_t first, std::size_t count) {
  std::vector<LabPacking> out;
  for (std::uint64_t s = first; out.size() < count; ++s) {
    if (s >= first + std::max<std::uint64_t>(job.seeds_per_case, count + 1))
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
    if (!Seated(base)) {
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

void MakeCase(const HarnessJob& job, const std::string& dir, const std::string& effect, const nlohmann::json& values,
              const std::vector<LabPacking>& lab, const nlohmann::json& scenario) {
  const std::string tmp = dir + ".partial";
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  nlohmann::json run = WithBonds(scenario);
  if (effect != "none") run["effects"][effect] = values;
  for (std::size_t r = 0; r < lab.size(); ++r) {
    const protocol::ProtocolResult res = effect == "none" ? lab[r].baseline : protocol::RunBondedStage(lab[r].state, run);
    WriteCurve(tmp + "/replicate_" + std::to_string(r + 1) + ".csv", res,
               "packing seed " + std::to_string(lab[r].seed) + "; the truth is in truth.json");
  }
  std::ofstream(tmp + "/scenario.json") << job.diagnosis.scenario.dump(2) << '\n';
  nlohmann::json seeds = nlohmann::json::array();
  for (const LabPacking& p : lab) seeds.push_back(p.seed);
  std::ofstream(tmp + "/truth.json") << nlohmann::json{{"effect", effect}, {"parameters", values}, {"packing_seeds", seeds}}.dump(2)
                                     << '\n';
  fs::remove_all(dir);
  fs::rename(tmp, dir);
}

// Over several ranks: rank 0's case folder, file by file, copied into this rank's (a scratch folder),
// so that every rank diagnoses the same cases whether rank 0 made them now or found them made.
void ShareCase(const std::string& dir) {
  if (farm::Size() == 1) return;
  nlohmann::json files = nlohmann::json::object();
  if (farm::IsRoot())
    for (const auto& f : fs::directory_iterator(dir))
      if (f.is_regular_file()) {
        std::ifstream in(f.path(), std::ios::binary);
        files[f.path().filename().string()] =
            nlohmann::json::binary(std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()));
      }
  const std::vector<std::uint8_t> sent = farm::IsRoot() ? nlohmann::json::to_cbor(files) : std::vector<std::uint8_t>{};
  const std::string got = farm::Broadcast(std::string(sent.begin(), sent.end()));
  if (farm::IsRoot()) return;
  fs::remove_all(dir);
  fs::create_directories(dir);
  const nlohmann::json received = nlohmann::json::from_cbor(got.begin(), got.end());  // outlives the loop's items()
  for (const auto& [name, bytes] : received.items()) {
    std::ofstream out(dir + "/" + name, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.get_binary().data()), static_cast<std::streamsize>(bytes.get_binary().size()));
  }
}

}  // namespace

void MakeCases(const HarnessJob& job, const std::string& dir) {
  fs::create_directories(dir);
  const std::vector<std::string> effects = job.effects.empty() ? DefaultHarnessEffects() : job.effects;
  const nlohmann::json& scenario = job.diagnosis.scenario;
  std::size_t index = 0;
  auto make = [&](const std::string& name, const std::string& effect, std::size_t strength) {
    const std::string case_dir = dir + "/" + name;
    const std::uint64_t first = job.lab_first_seed + job.seeds_per_case * index++;  // packings of its own
    // Rank 0's folder decides, for every rank: the ranks make a case together (its runs spread).
    if (farm::Broadcast(CaseDone(case_dir) ? "1" : "0") == "1") return ShareCase(case_dir);
    Say(job, "making case " + name);
    const std::vector<LabPacking> lab = LabPackings(job, scenario, first, job.replicates);
    nlohmann::json values = nlohmann::json::object();
    if (effect != "none") {
      const protocol::EffectSpec* spec = protocol::FindEffect(effect);
      if (!spec) throw std::invalid_argument("gap-check: unknown effect '" + effect + "'");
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
      std::mt19937_64 rng(job.seed * 1000003ULL + index);
      std::uniform_real_distribution<double> u01;
      for (const HiddenRange& h : HiddenRanges(effect)) {
        // Strength k of n in the k-th slice of the range.
        const double u = (static_cast<double>(strength) + u01(rng)) / static_cast<double>(job.strengths);
        double v = h.log ? h.lo * std::pow(h.hi / h.lo, u) : h.lo + (h.hi - h.lo) * u;
        if (h.relative) v *= probe.at(h.key);
        values[h.key] = v;
      }
    }
    MakeCase(job, case_dir, effect, values, lab, scenario);
    ShareCase(case_dir);
  };
  for (const std::string& e : effects)
    for (std::size_t s = 0; s < job.strengths; ++s) make(e + "_" + std::to_string(s + 1), e, s);
  for (std::size_t n = 0; n < job.null_cases; ++n) make("none_" + std::to_string(n + 1), "none", 0);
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
  return t;
}

// The truth effect's refit in the ranking, or null.
const nlohmann::json* RefitOf(const nlohmann::json& gap, const std::string& effect) {
  for (const auto& r : gap.at("ranking"))
    if (r.at("effect") == effect && r.contains("refit")) return &r.at("refit");
  return nullptr;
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
    const std::string out = job.out + "/" + name;
    if (farm::IsRoot()) fs::create_directories(out);  // the other ranks write nothing there
    g.log_path = out + "/evaluations.jsonl";
    g.progress = [&](const std::string& line) { Say(job, name + ": " + line); };
    const auto c0 = std::chrono::steady_clock::now();
    const GapResult r = RunGap(g);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
    if (on_case) on_case(name, r);
    const std::string effect = truth["effect"];
    const std::string verdict = r.json.at("verdict").at("effect");
    nlohmann::json row = {{"case", name}, {"truth", effect}, {"verdict", verdict}, {"seconds", seconds},
                          {"evaluations_base", r.json.at("evaluations").at("base_fit")},
                          {"evaluations_beyond_base", r.json.at("evaluations").at("beyond_base")}};
    if (effect != "unknown") row["correct"] = verdict == effect;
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
          const double tv = truth["parameters"][key], v = p.at("value"), s = p.value("sigma", 0.0);
          const bool ok = std::abs(v - tv) <= 2.0 * s;
          within = within && ok;
          rec.push_back({{"parameter", key}, {"truth", tv}, {"value", v}, {"sigma", s}, {"within_2_sigma", ok}});
        }
        row["recovered"] = rec;
        row["recovered_within_2_sigma"] = within;
      } else {
        row["note"] = "the true effect was not refitted (screened out)";
      }
    }
    score["cases"].push_back(row);
  }
  // Totals against the targets of the issue.
  std::size_t effect_cases = 0, correct = 0, null_cases = 0, null_correct = 0, shrink70 = 0, held50 = 0, recovered = 0, refitted = 0;
  std::size_t most_beyond = 0;
  for (const auto& row : score["cases"]) {
    most_beyond = std::max<std::size_t>(most_beyond, row.at("evaluations_beyond_base").get<std::size_t>());
    if (row.at("truth") == "unknown") continue;
    if (row.at("truth") == "none") {
      ++null_cases;
      null_correct += row.at("correct").get<bool>();
      continue;
    }
    ++effect_cases;
    correct += row.at("correct").get<bool>();
    if (row.contains("shrink_fitted")) {
      ++refitted;
      shrink70 += row.at("shrink_fitted").get<double>() >= 0.7;
      held50 += row.at("shrink_held_out").is_number() && row.at("shrink_held_out").get<double>() >= 0.5;
      recovered += row.value("recovered_within_2_sigma", false);
    }
  }
  score["totals"] = {{"effect_cases", effect_cases}, {"top1_correct", correct}, {"null_cases", null_cases},
                     {"none_correct", null_correct}, {"true_effect_refitted", refitted},
                     {"shrink_fitted_at_least_70pc", shrink70}, {"shrink_held_out_at_least_50pc", held50},
                     {"recovered_within_2_sigma", recovered}, {"most_evaluations_beyond_base", most_beyond},
                     {"wall_seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()}};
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
  md << "| case | truth | verdict | correct | shrink fitted | shrink held out | parameter: truth / fitted +- 1 sigma | "
        "evaluations (base + beyond) | wall s |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& row : score.at("cases")) {
    std::ostringstream rec;
    rec.precision(3);
    if (row.contains("recovered"))
      for (const auto& p : row.at("recovered"))
        rec << p.at("parameter").get<std::string>() << ": " << p.at("truth").get<double>() << " / " << p.at("value").get<double>()
            << " +- " << p.at("sigma").get<double>() << (p.at("within_2_sigma").get<bool>() ? " (ok) " : " (off) ");
    if (row.contains("note")) rec << row.at("note").get<std::string>();
    md << "| " << row.at("case").get<std::string>() << " | " << row.at("truth").get<std::string>() << " | "
       << row.at("verdict").get<std::string>() << " | " << (row.contains("correct") ? (row.at("correct").get<bool>() ? "yes" : "no") : "-")
       << " | " << pct(row, "shrink_fitted") << " | " << pct(row, "shrink_held_out") << " | " << rec.str() << " | "
       << row.at("evaluations_base") << " + " << row.at("evaluations_beyond_base") << " | "
       << static_cast<long>(std::lround(row.at("seconds").get<double>())) << " |\n";
  }
  const nlohmann::json& t = score.at("totals");
  md << "\nTop-1 attribution " << t.at("top1_correct") << " of " << t.at("effect_cases") << " (target: 10 of 12); \"none\" "
     << t.at("none_correct") << " of " << t.at("null_cases") << " (target: 3 of 4). Of the " << t.at("true_effect_refitted")
     << " cases whose true effect was refitted: fitted gap shrinks by >= 70 % in " << t.at("shrink_fitted_at_least_70pc")
     << ", held-out gap by >= 50 % in " << t.at("shrink_held_out_at_least_50pc") << ", parameters within 2 sigma in "
     << t.at("recovered_within_2_sigma") << ". At most " << t.at("most_evaluations_beyond_base")
     << " evaluations beyond the base fit (target: 60). Wall time " << static_cast<long>(std::lround(t.at("wall_seconds").get<double>()))
     << " s.\n";
  return md.str();
}

}  // namespace agglofit::calibration::gap
