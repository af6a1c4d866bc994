// `agglofit synth`: synthetic twin curves at known bond parameters (never measurements);
// `agglofit fit`: E_b and sigma_c (or other parameters) fitted to sigma_1(dL/D) curves.
#include <omp.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "agglofit/calibration/fitters.h"
#include "agglofit/engine/json_reader.h"
#include "commands.h"
#include "plot.h"
#include "protocol_outputs.h"

namespace agglofit::app {

namespace {

using namespace agglofit::engine;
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
  for (int r = 0; r < o.replicates; ++r) {
    const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(r);
    std::fprintf(stderr, "replicate %d (packing seed %llu)\n", r + 1, static_cast<unsigned long long>(seed));
    Tablet tablet = PrepareTablet(base, seed, o.cache, TabletProgress());
    nlohmann::json j = tablet.state.scenario;
    ApplyOverride(j, "engine.bond.E_b_Pa=" + nlohmann::json(o.E_b_MPa * 1e6).dump());
    ApplyOverride(j, "engine.bond.sigma_c_Pa=" + nlohmann::json(o.sigma_c_MPa * 1e6).dump());
    ApplyOverride(j, "engine.bond.tau_c_Pa=" + nlohmann::json(o.sigma_c_MPa * 1e6).dump());
    if (base.contains("diametral")) j["diametral"] = base["diametral"];
    const Scenario sc = ParseScenario(j);
    const ProtocolResult res = RunProtocol(sc, ProtocolOptions{}, std::move(tablet.state));
    std::ostringstream s;
    s.precision(9);
    s << "# synthetic twin curve made by agglofit synth: a simulation, not a measurement\n"
      << "# E_b = " << o.E_b_MPa << " MPa, sigma_c = tau_c = " << o.sigma_c_MPa << " MPa, packing seed " << seed
      << ", N = " << sc.sample.particles << ", sigma_z = " << sc.compaction.sigma_z / 1e6 << " MPa\n"
      << "# tablet radius " << res.record.tablet_radius << " m, thickness " << res.record.tablet_thickness << " m\n"
      << "dLD,sigma1_MPa\n";
    for (const CurveRow& row : res.diametral.curve) s << row.dLD << ',' << row.sigma1 / 1e6 << '\n';
    const std::string path = o.out + "/replicate_" + std::to_string(r + 1) + ".csv";
    WriteFileAtomically(path, s.str());
    std::fprintf(stderr, "\r\033[K  %s: sigma_f %.4f MPa at dL/D %.4f\n", path.c_str(),
                 res.diametral.curve[res.diametral.peak_row].sigma1 / 1e6, res.diametral.curve[res.diametral.peak_row].dLD);
  }
}

struct FitCommandOptions {
  std::string config, out = "out/fit", cache = "out/tablets";
  std::vector<std::string> curves, sets;
  std::vector<std::string> parameters{"E_b", "sigma_c"};
  std::vector<std::uint64_t> tablet_seeds{1};
  FitOptions fit;
  double radius_m = 0.0, thickness_m = 0.0;
  std::size_t grid_points = 60;
};

void WriteFitOutputs(const std::string& dir, CurveObjective& objective, const FitResult& r) {
  const CurveSet& d = objective.data();
  const std::vector<double> fitted = objective.SimulatedMean(objective.Evaluate(r.values));
  std::ostringstream s;
  s.precision(9);
  s << "dLD,lab_mean_MPa,lab_sd_MPa,weight_MPa,fit_MPa\n";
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
      "plot 'fit_curve.csv' using 1:($2-$3):($2+$3) with filledcurves fc rgb '#c8d8f0' title 'lab mean +- sd', "
      "'' using 1:2 with lines lw 2 lc rgb '#2050a0' title 'lab mean', '' using 1:5 with lines lw 2 lc rgb '#c03020' "
      "title 'fitted DEM'\n");
  if (!why.empty()) std::fprintf(stderr, "agglofit fit: warning: no PNG: %s\n", why.c_str());
}

void RunFit(const FitCommandOptions& o) {
  std::filesystem::create_directories(o.out);
  const nlohmann::json base = BaseScenario(o.config, o.sets);
  std::vector<Curve> curves;
  std::vector<std::string> warnings;
  for (const std::string& f : o.curves)
    for (Curve& c : ReadCurves(f, {o.radius_m, o.thickness_m}, warnings)) curves.push_back(std::move(c));
  for (const std::string& w : warnings) std::fprintf(stderr, "agglofit fit: warning: %s\n", w.c_str());
  CurveSet data = Resample(std::move(curves), o.grid_points);
  std::vector<Tablet> tablets;
  for (std::uint64_t seed : o.tablet_seeds) {
    tablets.push_back(PrepareTablet(base, seed, o.cache, TabletProgress()));
    std::fprintf(stderr, "\r\033[K  tablet of seed %llu: %s\n", static_cast<unsigned long long>(seed),
                 tablets.back().checkpoint.c_str());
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
  j["tablet_seeds"] = o.tablet_seeds;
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

void RegisterFit(CLI::App& app) {
  auto o = std::make_shared<FitCommandOptions>();
  CLI::App* cmd = app.add_subcommand("fit", "fit bond parameters to sigma_1(dL/D) curves (NLopt or Ceres)");
  cmd->add_option("config", o->config, "scenario JSON (default: the default scenario)")->check(CLI::ExistingFile);
  cmd->add_option("--curves", o->curves, "curve CSV files (dLD,sigma1_MPa or displacement_m,force_N)")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "output folder")->capture_default_str();
  cmd->add_option("--method", o->fit.method, "nlopt or ceres")->check(CLI::IsMember({"nlopt", "ceres"}))->capture_default_str();
  cmd->add_option("--parameters", o->parameters, "parameters to fit: E_b sigma_c tau_c bond_radius")->delimiter(',');
  cmd->add_option("--max-evaluations", o->fit.max_evaluations, "DEM evaluation budget")->capture_default_str();
  cmd->add_option("--global-evaluations", o->fit.global_evaluations, "NLopt: evaluations of the global stage")
      ->capture_default_str();
  cmd->add_option("--tablet-seeds", o->tablet_seeds, "packing seeds of the tablets fitted at once")->delimiter(',');
  cmd->add_option("--radius-m", o->radius_m, "tablet radius, for displacement/force curves [m]");
  cmd->add_option("--thickness-m", o->thickness_m, "tablet thickness, for displacement/force curves [m]");
  cmd->add_option("--set", o->sets, "scenario override path=value (repeatable)");
  cmd->add_option("--cache", o->cache, "folder of prepared tablets")->capture_default_str();
  cmd->callback([o] { RunFit(*o); });
}

}  // namespace agglofit::app
