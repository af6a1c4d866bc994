#include "agglofit/calibration/fit_run.h"

#include <chrono>
#include <sstream>
#include <stdexcept>

#include "agglofit/calibration/curve_csv.h"
#include "agglofit/calibration/farm.h"
#include "agglofit/calibration/fit_warnings.h"
#include "agglofit/calibration/plateau_restart.h"
#include "agglofit/engine/json_reader.h"
#include "agglofit/protocol/scenario.h"

namespace agglofit::calibration {

std::vector<Tablet> PreparePackings(const nlohmann::json& scenario, std::uint64_t first_seed, std::size_t count,
                                    const std::string& cache_dir, const PreparationProgress& progress) {
  const std::size_t side = RunsOnePerThread(count);
  if (side > 1 && progress.one_per_thread) progress.one_per_thread(count, side);
  return PrepareTablets(scenario, first_seed, count, cache_dir, progress.seed_replaced, progress.stage,
                        progress.interrupted);
}

namespace {

void Warn(const FitProgress& p, const std::string& w) {
  if (p.warning) p.warning(w);
}

CurveSet ReadData(const FitJob& job, std::vector<std::string>& warnings) {
  std::vector<Curve> curves;
  for (const std::string& f : job.curves)
    for (Curve& c : ReadCurves(f, job.tablet_size, warnings)) curves.push_back(std::move(c));
  for (const std::string& w : warnings) Warn(job.progress, w);
  return Resample(std::move(curves), job.grid_points);
}

std::vector<Tablet> PrepareFitTablets(const FitJob& job, std::size_t replicates) {
  if (job.tablets > 0 || job.tablet_seeds.empty()) {
    const std::size_t count = job.tablets > 0 ? job.tablets : replicates;
    return PreparePackings(job.scenario, 1, count, job.cache, job.progress.preparation);
  }
  std::vector<Tablet> tablets;
  for (std::uint64_t seed : job.tablet_seeds)
    tablets.push_back(PrepareTablet(job.scenario, seed, job.cache, job.progress.preparation.stage));
  return tablets;
}

// On 1,000-particle twins, 4 replicates fitted on 3 tablets put sigma_c 16 % low (2-3 sigma);
// 16 on 16 put it within 5 % and 1 sigma (README, twin recovery).
std::string FewerTabletsWarning(std::size_t replicates, std::size_t tablets) {
  return "the data are the mean of " + std::to_string(replicates) + " curves but the fit runs " +
         std::to_string(tablets) +
         " tablet(s): the mean of fewer packings is sharper than the data mean and keeps those "
         "packings' own strength, which biases the fit by more than its 1-sigma (on the shipped twins, one tablet for "
         "three curves: E_b 28 % high); --tablets " +
         std::to_string(replicates) + " compares like with like";
}

// The scenario with every parameter at its lower (then upper) bound must parse: a misspelt dotted key
// or bounds that the scenario refuses are found before any tablet is prepared, not at the first
// evaluation.
void CheckParametersApply(const ParameterSpace& space, const nlohmann::json& scenario) {
  for (const double u : {0.0, 1.0}) {
    nlohmann::json j = scenario;
    try {
      space.Apply(space.Values(std::vector<double>(space.size(), u)), j);
      (void)protocol::ParseScenario(j);
    } catch (const engine::ConfigError& e) {
      throw std::invalid_argument(std::string("the fit parameters at their ") + (u == 0.0 ? "lower" : "upper") +
                                  " bounds give a scenario that is refused: " + e.what());
    }
  }
}

}  // namespace

FitRun RunFitJob(const FitJob& job) {
  const ParameterSpace space = ParameterSpace::Make(job.parameters);
  CheckParametersApply(space, job.scenario);
  std::vector<std::string> warnings;
  CurveSet data = ReadData(job, warnings);
  if (job.check_data) job.check_data(data);
  std::vector<Tablet> tablets = PrepareFitTablets(job, data.on_grid.size());
  std::vector<std::uint64_t> seeds;
  for (const Tablet& t : tablets) {
    seeds.push_back(t.state.scenario.at("sample").at("seed").get<std::uint64_t>());
    if (job.progress.tablet_ready) job.progress.tablet_ready(seeds.back(), t.checkpoint);
  }
  if (const std::size_t R = data.on_grid.size(); tablets.size() < R) {
    warnings.push_back(FewerTabletsWarning(R, tablets.size()));
    Warn(job.progress, warnings.back());
  }
  ObjectiveOptions oo;
  oo.log_path = job.log_path;
  oo.on_log_line_skipped = [&](const std::string& w) {
    warnings.push_back(w);
    Warn(job.progress, w);
  };
  if (job.progress.evaluation)
    oo.on_evaluation = [&job, &space](const Evaluation& e, std::size_t count) { job.progress.evaluation(e, count, space); };
  CurveObjective objective(job.scenario, std::move(tablets), std::move(data), space, oo);
  if (objective.evaluations() && job.progress.resumed) job.progress.resumed(objective.evaluations(), oo.log_path);

  FitRun run;
  const auto on_plateau = [&objective](const Evaluation& e) {
    return OnUnbrokenPlateau(objective.data().mean, objective.SimulatedMean(e));
  };
  const std::size_t before_start = objective.simulations();
  const auto t0 = std::chrono::steady_clock::now();
  const PlateauStart start = StartOffThePlateau(objective, job.fit, job.plateau_start_evaluations, on_plateau);
  FitOptions fit = job.fit;
  if (!start.report.is_null()) {
    const bool moved = start.report.at("moved").get<bool>();
    if (moved) fit.start = start.start;
    if (job.progress.note)
      job.progress.note("the start is on the plateau of unbroken bonds (the tablets still rise where the data have "
                        "broken): " + std::to_string(start.report.at("points").size()) +
                        " evaluations lowered the bond strengths; " +
                        (moved ? "the fit starts from " + objective.space().Text(start.start)
                               : std::string("none broke inside the window, so the fit starts where it was told")));
  }
  FitResult first = Fit(objective, fit);
  first.simulations = objective.simulations() - before_start;  // the start's points included
  first.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  PlateauRestart restart = RestartOffThePlateau(objective, job.fit, job.plateau_restart_evaluations, first,
                                                objective.CachedValues(), on_plateau);
  run.result = std::move(restart.result);
  run.space = objective.space();
  run.json = run.result.ToJson(run.space);
  run.json["curves"] = job.curves;
  run.json["replicates"] = objective.data().replicates.size();
  run.json["tablet_seeds"] = seeds;
  run.json["scenario"] = job.scenario;
  run.json["plateau_start"] = start.report;
  run.json["plateau_restart"] = restart.report;
  run.json["ranks"] = farm::Size();  // the MPI ranks the runs were spread over (farm.h)
  run.data = objective.data();
  run.weights = objective.weights();
  run.fitted_mean = objective.SimulatedMean(objective.Evaluate(run.result.values));
  std::vector<std::string> about_result = WideSigmaWarnings(run.space, run.result);
  if (auto w = UnbrokenFitWarning(run.data.grid, run.data.mean, run.fitted_mean)) about_result.push_back(*w);
  std::vector<const Evaluation*> evaluated;
  for (const std::vector<double>& v : objective.CachedValues()) evaluated.push_back(&objective.Evaluate(v));
  if (auto w = BetterPointWarning(run.space, run.result, evaluated)) about_result.push_back(*w);
  for (const std::string& w : about_result) {
    warnings.push_back(w);
    Warn(job.progress, w);
  }
  run.json["warnings"] = warnings;
  if (job.full_curve) run.fitted_curve = objective.Curve(run.result.values);
  return run;
}

std::string FitCurveCsv(const FitRun& run) {
  const CurveSet& d = run.data;
  std::ostringstream s;
  s.precision(9);
  s << curve_column::kDLD << ",data_mean_MPa,data_sd_MPa,weight_MPa,fit_MPa\n";
  for (std::size_t k = 0; k < d.grid.size(); ++k)
    s << d.grid[k] << ',' << d.mean[k] / 1e6 << ',' << d.sd[k] / 1e6 << ',' << run.weights[k] / 1e6 << ','
      << run.fitted_mean[k] / 1e6 << '\n';
  return s.str();
}

}  // namespace agglofit::calibration
