// `agglofit synth`: synthetic twin curves at known bond parameters (never measurements);
// `agglofit fit`: E_b and sigma_c (or other parameters) fitted to sigma_1(dL/D) curves;
// `agglofit characterise`: fit, breakage mode, and the place on the paper's mode map.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "agglofit/calibration/breakage_mode.h"
#include "agglofit/calibration/fitters.h"
#include "agglofit/engine/json_reader.h"
#include "agglofit/protocol/bonded_stage.h"
#include "classification_report.h"
#include "commands.h"
#include "fit_run.h"
#include "plot.h"
#include "protocol_outputs.h"

namespace agglofit::app {

namespace {

using namespace agglofit::engine;
using namespace agglofit::protocol;
using namespace agglofit::calibration;

nlohmann::json BaseScenario(const std::string& config, const std::vector<std::string>& sets) {
  nlohmann::json j = config.empty() ? nlohmann::json::object() : ReadJsonFile(config);
  for (const std::string& s : sets) ApplyOverride(j, s);
  ParseScenario(j, config.empty() ? "$" : config + ": $");  // validate now, with the file's name
  return j;
}

ProtocolOptions::Progress TabletProgress() {
  return [](const ProgressInfo& p) {
    std::fprintf(stderr, "\r\033[K  preparing tablet: %-11s %s", p.stage, p.quantity.c_str());
  };
}

// `count` tablets from packing seed `first` on, saying which failing seed was replaced.
std::vector<Tablet> PreparePackings(const nlohmann::json& base, std::uint64_t first, std::size_t count,
                                    const std::string& cache) {
  const auto skipped = [](std::uint64_t seed, const std::string& why) {
    std::fprintf(stderr, "\r\033[K  packing seed %llu failed, the next seed replaces it: %s\n",
                 static_cast<unsigned long long>(seed), why.c_str());
  };
  if (WholeTabletsPerThread(count))
    std::fprintf(stderr, "preparing %zu tablets (or reusing them from %s), one per thread\n", count, cache.c_str());
  return PrepareTablets(base, first, count, cache, skipped, TabletProgress());
}

struct SynthOptions {
  double E_b_MPa = 220.0, sigma_c_MPa = 12.0;
  int replicates = 3;
  std::uint64_t seed = 1;
  std::string config, out = "out/synth", cache = "out/tablets";
  std::vector<std::string> sets;
};

void RunSynth(const SynthOptions& o) {
  std::filesystem::create_directories(o.out);
  const nlohmann::json base = BaseScenario(o.config, o.sets);
  std::vector<Tablet> tablets = PreparePackings(base, o.seed, static_cast<std::size_t>(o.replicates), o.cache);
  // What each simulated tablet measured (porosity, BCN, r_b, seating checks ...), beside the curves.
  nlohmann::json record = {{"E_b_MPa", o.E_b_MPa}, {"sigma_c_MPa", o.sigma_c_MPa}, {"replicates", nlohmann::json::array()}};
  for (int r = 0; r < o.replicates; ++r) {
    Tablet& tablet = tablets[static_cast<std::size_t>(r)];
    const auto seed = tablet.state.scenario.at("sample").at("seed").get<std::uint64_t>();
    nlohmann::json j = base;
    ApplyOverride(j, "engine.bond.E_b_Pa=" + nlohmann::json(o.E_b_MPa * 1e6).dump());
    ApplyOverride(j, "engine.bond.sigma_c_Pa=" + nlohmann::json(o.sigma_c_MPa * 1e6).dump());
    ApplyOverride(j, "engine.bond.tau_c_Pa=" + nlohmann::json(o.sigma_c_MPa * 1e6).dump());
    const ProtocolResult res = RunBondedStage(std::move(tablet.state), j);
    const Scenario sc = ParseScenario(res.scenario);
    std::ostringstream s;
    s.precision(9);
    s << "# synthetic twin curve made by agglofit synth: a simulation, not a measurement\n"
      << "# E_b = " << o.E_b_MPa << " MPa, sigma_c = tau_c = " << o.sigma_c_MPa << " MPa, packing seed " << seed
      << ", N = " << sc.sample.particles << ", sigma_z = " << sc.compaction.sigma_z / 1e6 << " MPa\n"
      << "# tablet radius " << res.record.tablet_radius << " m, thickness " << res.record.tablet_thickness << " m\n"
      << "# break_rate_norm and kinetic_energy_ratio: the simulation's Fig. 11c-d columns (a lab curve has neither)\n"
      << "dLD,sigma1_MPa,break_rate_norm,kinetic_energy_ratio\n";
    for (const CurveRow& row : res.diametral.curve)
      s << row.dLD << ',' << row.sigma1 / 1e6 << ',' << row.break_rate << ',' << row.kinetic_energy_ratio << '\n';
    const std::string path = o.out + "/replicate_" + std::to_string(r + 1) + ".csv";
    WriteFileAtomically(path, s.str());
    nlohmann::json summary = Summary(res);
    summary.erase("scenario");
    record["replicates"].push_back({{"file", path}, {"packing_seed", seed}, {"summary", std::move(summary)}});
    WriteFileAtomically(o.out + "/synth.json", record.dump(2) + "\n");
    std::fprintf(stderr, "\r\033[K  %s (packing seed %llu): sigma_f %.4f MPa at dL/D %.4f\n", path.c_str(),
                 static_cast<unsigned long long>(seed),
                 res.diametral.curve[res.diametral.peak_row].sigma1 / 1e6, res.diametral.curve[res.diametral.peak_row].dLD);
  }
}

void WriteFitOutputs(const std::string& dir, CurveObjective& objective, const FitResult& r) {
  const CurveSet& d = objective.data();
  const std::vector<double> fitted = objective.SimulatedMean(objective.Evaluate(r.values));
  std::ostringstream s;
  s.precision(9);
  s << "dLD,data_mean_MPa,data_sd_MPa,weight_MPa,fit_MPa\n";
  for (std::size_t k = 0; k < d.grid.size(); ++k)
    s << d.grid[k] << ',' << d.mean[k] / 1e6 << ',' << d.sd[k] / 1e6 << ',' << objective.weights()[k] / 1e6 << ','
      << fitted[k] / 1e6 << '\n';
  WriteFileAtomically(dir + "/fit_curve.csv", s.str());
  std::ostringstream title;
  title.precision(4);
  for (std::size_t k = 0; k < r.values.size(); ++k)
    title << (k ? ", " : "") << objective.space()[k].name << " = " << r.values[k] << " +- " << r.sigma[k] << " "
          << objective.space()[k].unit;
  const std::string why = RenderGnuplot(
      dir, "fit",
      "set title '" + title.str() + "'\nset xlabel 'dL/D [-]'\nset ylabel 'sigma_1 [MPa]'\n"
      "plot 'fit_curve.csv' using 1:($2-$3):($2+$3) with filledcurves fc rgb '#c8d8f0' title 'data mean +- sd', "
      "'' using 1:2 with lines lw 2 lc rgb '#2050a0' title 'data mean', '' using 1:5 with lines lw 2 lc rgb '#c03020' "
      "title 'fitted DEM'\n");
  if (!why.empty()) std::fprintf(stderr, "agglofit fit: warning: no PNG: %s\n", why.c_str());
}

}  // namespace

FitOutcome RunFit(const FitCommandOptions& o, bool full_curve) {
  std::filesystem::create_directories(o.out);
  const nlohmann::json base = BaseScenario(o.config, o.sets);
  std::vector<Curve> curves;
  std::vector<std::string> warnings;
  for (const std::string& f : o.curves)
    for (Curve& c : ReadCurves(f, {o.radius_m, o.thickness_m}, warnings)) curves.push_back(std::move(c));
  for (const std::string& w : warnings) std::fprintf(stderr, "agglofit fit: warning: %s\n", w.c_str());
  CurveSet data = Resample(std::move(curves), o.grid_points);
  std::vector<Tablet> tablets;
  if (o.tablets > 0) {
    tablets = PreparePackings(base, 1, o.tablets, o.cache);
  } else {
    for (std::uint64_t seed : o.tablet_seeds) tablets.push_back(PrepareTablet(base, seed, o.cache, TabletProgress()));
  }
  std::vector<std::uint64_t> seeds;
  for (const Tablet& t : tablets) {
    seeds.push_back(t.state.scenario.at("sample").at("seed").get<std::uint64_t>());
    std::fprintf(stderr, "\r\033[K  tablet of seed %llu: %s\n", static_cast<unsigned long long>(seeds.back()),
                 t.checkpoint.c_str());
  }
  if (const std::size_t R = data.on_grid.size(); tablets.size() < R) {
    // On 1,000-particle twins, 4 replicates fitted on 3 tablets put sigma_c 16 % low (2-3 sigma);
    // 16 on 16 put it within 5 % and 1 sigma (README, twin recovery).
    warnings.push_back("the data are the mean of " + std::to_string(R) + " curves but the fit runs " +
                       std::to_string(tablets.size()) +
                       " tablet(s): the mean of fewer packings is sharper than the data mean, which pulls the fit "
                       "towards weaker bonds, and the 1-sigma does not include that; --tablets " +
                       std::to_string(R) + " compares like with like");
    std::fprintf(stderr, "agglofit fit: warning: %s\n", warnings.back().c_str());
  }
  ObjectiveOptions oo;
  oo.log_path = o.out + "/evaluations.jsonl";
  const ParameterSpace space = ParameterSpace::Make(o.parameters);
  oo.on_evaluation = [&space](const Evaluation& e, std::size_t count) {
    std::string p;
    for (std::size_t k = 0; k < e.values.size(); ++k)
      p += (k ? ", " : "") + space[k].name + " " + std::to_string(e.values[k]).substr(0, 7) + " " + space[k].unit;
    if (e.ok) std::fprintf(stderr, "evaluation %2zu: %s -> cost %.4g (%.1f s)\n", count, p.c_str(), e.cost, e.seconds);
    else std::fprintf(stderr, "evaluation %2zu: %s -> infeasible: %s\n", count, p.c_str(), e.failure.c_str());
  };
  CurveObjective objective(base, std::move(tablets), std::move(data), space, oo);
  if (objective.evaluations())
    std::fprintf(stderr, "resuming: %zu evaluations reloaded from %s\n", objective.evaluations(), oo.log_path.c_str());
  const FitResult r = Fit(objective, o.fit);
  nlohmann::json j = r.ToJson(objective.space());
  j["curves"] = o.curves;
  j["replicates"] = objective.data().replicates.size();
  j["tablet_seeds"] = seeds;
  j["scenario"] = base;
  j["warnings"] = warnings;
  WriteFileAtomically(o.out + "/fit.json", j.dump(2) + "\n");
  WriteFitOutputs(o.out, objective, r);
  for (std::size_t k = 0; k < r.values.size(); ++k)
    std::printf("%s = %.4g +- %.2g %s\n", space[k].name.c_str(), r.values[k], r.sigma[k], space[k].unit.c_str());
  std::printf("%zu evaluations (%zu DEM runs, %zu infeasible) in %.1f s; %s; residual RMS %.3f (pre-peak %.3f, post-peak %.3f)\n",
              r.evaluations, r.simulations, r.infeasible, r.seconds, r.termination.c_str(), r.rms, r.rms_pre_peak,
              r.rms_post_peak);
  std::printf("outputs in %s: fit.json, fit_curve.csv, fit.png, evaluations.jsonl\n", o.out.c_str());
  FitOutcome out{r, objective.data(), {}, j};
  if (full_curve) out.fitted = objective.Curve(r.values);
  return out;
}

namespace {

struct CharacteriseOptions {
  FitCommandOptions fit;
  std::string name = "material", facts = "data/paper_facts.json";
};

// The paper's mode map at 153 MPa (Sec. 4.1.4, 4.1.6): the region of a point (sigma_c/E_b, E_b/E).
std::string MapRegion(double ratio, double eb_over_e) {
  if (eb_over_e >= 1.0 && ratio < 0.01) return "brittle (E_b >= E, sigma_c < 0.01 E_b)";
  if (ratio < 0.1) return "semi-brittle (sigma_c/E_b < 0.1)";
  if (ratio > 0.15) return "ductile (sigma_c/E_b > 0.15)";
  return "transition (0.1 <= sigma_c/E_b <= 0.15)";
}

void RunCharacterise(const CharacteriseOptions& o) {
  const nlohmann::json facts = ReadJsonFile(o.facts);
  const double E = facts.at("table_1").at("particles").at("youngs_modulus_MPa").get<double>();  // particle E
  const ParameterSpace space = ParameterSpace::Make(o.fit.parameters);
  const std::size_t ie = space.Find("E_b"), is = space.Find("sigma_c");  // among the fitted parameters
  if (ie == space.size() || is == space.size())
    throw std::invalid_argument("characterise places E_b and sigma_c on the mode map: --parameters must include both");
  const FitOutcome f = RunFit(o.fit, true);
  const double eb = f.result.values[ie], sc = f.result.values[is];
  const double se = f.result.sigma[ie], ss = f.result.sigma[is];
  const double cov = f.result.covariance.empty() ? 0.0 : f.result.covariance[ie][is];
  const double ratio = sc / eb;
  const double ratio_rel_sd = std::sqrt(std::max(0.0, se * se / (eb * eb) + ss * ss / (sc * sc) - 2.0 * cov / (eb * sc)));

  const Curve lab{o.name + " (data mean)", f.data.grid, f.data.mean};
  const BreakageClassification lab_mode = ClassifyBreakage(lab);
  const SimulatedCurve fitted = FromCurveRows(f.fitted, o.name + " (fitted DEM)");
  const Curve& sim = fitted.curve;
  const BreakageClassification sim_mode = ClassifyBreakage(sim, fitted.extras);
  PrintClassification(lab, lab_mode);
  PrintClassification(sim, sim_mode);

  // The map: the paper's six variants (mid-points of their reported E_b and sigma_c), then this material.
  std::ostringstream csv;
  csv.precision(6);
  csv << "name,sigma_c_over_E_b,E_b_over_E,ratio_sd,E_b_over_E_sd,mode\n";
  const auto& variants = facts.at("variants_153_MPa").at("rows");
  for (const auto& v : variants) {
    const auto e = v.at("E_b_MPa").get<std::vector<double>>(), s = v.at("sigma_c_MPa").get<std::vector<double>>();
    const double em = 0.5 * (e.front() + e.back()), sm = 0.5 * (s.front() + s.back());
    csv << '"' << v.at("variant").get<std::string>() << "\"," << sm / em << ',' << em / E << ",0,0,\""
        << v.at("mode").get<std::string>() << "\"\n";
  }
  csv << '"' << o.name << " (fit)\"," << ratio << ',' << eb / E << ',' << ratio * ratio_rel_sd << ',' << se / E << ",\""
      << ToString(sim_mode.mode) << "\"\n";
  WriteFileAtomically(o.fit.out + "/mode_map.csv", csv.str());
  // gnuplot skips the header line without counting it: the variants are data points 0 .. n-1.
  const std::string last = std::to_string(variants.size() - 1), ours = std::to_string(variants.size());
  const std::string why = RenderGnuplot(
      o.fit.out, "mode_map",
      "set title 'Mode map at 153 MPa (Horabik et al. 2020, Sec. 4.1.4): the paper variants and this fit'\n"
      "set datafile separator ','\nset logscale xy\n"
      "set xlabel 'sigma_c / E_b [-]'\nset ylabel 'E_b / E [-]'\nset xrange [0.005:1]\nset yrange [0.005:2]\n"
      "set arrow from 0.1, graph 0 to 0.1, graph 1 nohead dt 2\nset arrow from 0.15, graph 0 to 0.15, graph 1 nohead dt 2\n"
      "set label 'semi-brittle' at 0.012, 0.008\nset label 'ductile' at 0.3, 0.008\n"
      "plot 'mode_map.csv' every ::0::" + last + " using 2:3 with points pt 7 ps 1.5 lc rgb '#2050a0' title 'paper variants', "
      "'' every ::0::" + last + " using 2:3:1 with labels offset 0,1 font ',8' notitle, "
      "'' every ::" + ours + "::" + ours + " using 2:3:4:5 with xyerrorbars pt 5 ps 1.5 lc rgb '#c03020' title 'this material (1 sigma)'\n");
  if (!why.empty()) std::fprintf(stderr, "agglofit characterise: warning: no PNG: %s\n", why.c_str());

  const double peak = *std::max_element(f.data.mean.begin(), f.data.mean.end());
  const std::string region = MapRegion(ratio, eb / E);
  const nlohmann::json j = {
      {"name", o.name},
      {"fit", f.json},
      {"mode_of_data", ClassificationToJson(lab, lab_mode)},
      {"mode_of_fitted_curve", ClassificationToJson(sim, sim_mode)},
      {"map", {{"sigma_c_over_E_b", ratio}, {"sigma_c_over_E_b_sd", ratio * ratio_rel_sd}, {"E_b_over_E", eb / E},
               {"E_b_over_E_sd", se / E}, {"particle_E_MPa", E}, {"region", region}}},
      {"sigma_f_data_MPa", peak / 1e6}};
  WriteFileAtomically(o.fit.out + "/characterise.json", j.dump(2) + "\n");
  std::printf("\n| material | E_b [MPa] | sigma_c [MPa] | sigma_f data [MPa] | mode (data) | mode (fitted DEM) | map region |\n"
              "|---|---|---|---|---|---|---|\n| %s | %.4g +- %.2g | %.4g +- %.2g | %.3f | %s | %s | %s |\n",
              o.name.c_str(), eb, se, sc, ss, peak / 1e6, std::string(ToString(lab_mode.mode)).c_str(),
              std::string(ToString(sim_mode.mode)).c_str(), region.c_str());
  std::printf("outputs in %s: characterise.json, mode_map.png, mode_map.csv, fit.png, fit.json, fit_curve.csv\n",
              o.fit.out.c_str());
}

}  // namespace

void RegisterSynth(CLI::App& app) {
  auto o = std::make_shared<SynthOptions>();
  CLI::App* cmd = app.add_subcommand("synth", "synthetic twin curves at known E_b, sigma_c (simulations, not measurements)");
  cmd->add_option("--Eb", o->E_b_MPa, "bond Young's modulus [MPa]")->required()->check(CLI::PositiveNumber);
  cmd->add_option("--sigma-c", o->sigma_c_MPa, "bond strength sigma_c = tau_c [MPa]")->required()->check(CLI::PositiveNumber);
  cmd->add_option("--replicates", o->replicates, "replicates, one packing seed each")->check(CLI::Range(1, 100));
  cmd->add_option("--seed", o->seed, "first packing seed");
  cmd->add_option("--config", o->config, "scenario JSON (default: the default scenario)")->check(CLI::ExistingFile);
  cmd->add_option("--set", o->sets, "scenario override path=value (repeatable)");
  cmd->add_option("--cache", o->cache, "folder of prepared tablets")->capture_default_str();
  cmd->add_option("--out", o->out, "output folder")->capture_default_str();
  cmd->callback([o] { RunSynth(*o); });
}

namespace {

void AddFitOptions(CLI::App* cmd, FitCommandOptions& o) {
  // The last --out / --cache wins, so a script's defaults can be overridden by its arguments.
  cmd->add_option("--out", o.out, "output folder")
      ->capture_default_str()
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  cmd->add_option("--method", o.fit.method, "nlopt or ceres")->check(CLI::IsMember({"nlopt", "ceres"}))->capture_default_str();
  cmd->add_option("--parameters", o.parameters, "parameters to fit, NAME[:LO:HI[:log|lin]]: E_b, sigma_c (tau_c follows it unless fitted), tau_c, "
                  "bond_radius, <effect>.<parameter>, or any dotted scenario key with bounds")->delimiter(',');
  cmd->add_option("--max-evaluations", o.fit.max_evaluations, "DEM evaluation budget")->capture_default_str();
  cmd->add_option("--global-evaluations", o.fit.global_evaluations, "NLopt: evaluations of the global stage")
      ->capture_default_str();
  CLI::Option* seeds =
      cmd->add_option("--tablet-seeds", o.tablet_seeds, "packing seeds of the tablets fitted at once")->delimiter(',');
  cmd->add_option("--tablets", o.tablets,
                  "fit this many tablets at once, packing seeds 1.. (a seed whose compaction fails is replaced)")
      ->check(CLI::Range(1, 1000))
      ->excludes(seeds);
  cmd->add_option("--radius-m", o.radius_m, "tablet radius, for displacement/force curves [m]");
  cmd->add_option("--thickness-m", o.thickness_m, "tablet thickness, for displacement/force curves [m]");
  cmd->add_option("--set", o.sets, "scenario override path=value (repeatable)");
  cmd->add_option("--cache", o.cache, "folder of prepared tablets")
      ->capture_default_str()
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
}

}  // namespace

void RegisterFit(CLI::App& app) {
  auto o = std::make_shared<FitCommandOptions>();
  CLI::App* cmd = app.add_subcommand("fit", "fit bond parameters to sigma_1(dL/D) curves (NLopt or Ceres)");
  cmd->add_option("config", o->config, "scenario JSON (default: the default scenario)")->check(CLI::ExistingFile);
  cmd->add_option("--curves", o->curves, "curve CSV files (dLD,sigma1_MPa or displacement_m,force_N)")
      ->required()->check(CLI::ExistingFile);
  AddFitOptions(cmd, *o);
  cmd->callback([o] { (void)RunFit(*o); });
}

void RegisterCharacterise(CLI::App& app) {
  auto o = std::make_shared<CharacteriseOptions>();
  o->fit.out = "out/characterise";
  o->fit.fit.method = "ceres";
  CLI::App* cmd = app.add_subcommand(
      "characterise", "fit, classify and place a material on the paper's mode map (sigma_c/E_b, E_b/E)");
  cmd->add_option("curves", o->fit.curves, "curve CSV files of one material (replicates)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--config", o->fit.config, "scenario JSON (default: the default scenario)")->check(CLI::ExistingFile);
  cmd->add_option("--name", o->name, "material name for the table row")->capture_default_str();
  cmd->add_option("--facts", o->facts, "the paper's facts (variants for the map)")->check(CLI::ExistingFile)->capture_default_str();
  AddFitOptions(cmd, o->fit);
  cmd->callback([o] { RunCharacterise(*o); });
}

}  // namespace agglofit::app
