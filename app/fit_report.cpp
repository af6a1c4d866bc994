#include "fit_report.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "agglofit/calibration/farm.h"
#include "plot.h"
#include "progress_line.h"

namespace agglofit::app {

using namespace agglofit::calibration;

PreparationProgress StderrPreparation(const std::string& cache) {
  PreparationProgress p;
  p.one_per_thread = [cache](std::size_t count, std::size_t side) {
    StderrProgress().Line(side == count
                              ? Printf("preparing %zu tablets (or reusing them from %s), one per thread", count, cache.c_str())
                              : Printf("preparing %zu tablets (or reusing them from %s), %zu side by side, one per thread, then the rest on all threads",
                                       count, cache.c_str(), side));
  };
  p.seed_replaced = [](std::uint64_t seed, const std::string& why) {
    StderrProgress().Line(Printf("  packing seed %llu failed, the next seed replaces it: %s",
                                 static_cast<unsigned long long>(seed), why.c_str()));
  };
  p.stage = [](const protocol::ProgressInfo& i) {
    StderrProgress().Status(Printf("  preparing tablet: %-11s %s", i.stage, i.quantity.c_str()));
  };
  return p;
}

namespace {

FitProgress StderrFitProgress(const std::string& cache) {
  FitProgress p;
  p.preparation = StderrPreparation(cache);
  p.warning = [](const std::string& w) { StderrProgress().Line("agglofit fit: warning: " + w); };
  p.note = [](const std::string& what) { StderrProgress().Line(what); };
  p.tablet_ready = [](std::uint64_t seed, const std::string& checkpoint) {
    StderrProgress().Line(Printf("  tablet of seed %llu: %s", static_cast<unsigned long long>(seed), checkpoint.c_str()));
  };
  p.resumed = [](std::size_t reloaded, const std::string& log) {
    StderrProgress().Line(Printf("resuming: %zu evaluations reloaded from %s", reloaded, log.c_str()));
  };
  p.evaluation = [](const Evaluation& e, std::size_t count, const ParameterSpace& space) {
    std::string values;
    for (std::size_t k = 0; k < e.values.size(); ++k)
      values += (k ? ", " : "") + space[k].name + " " + std::to_string(e.values[k]).substr(0, 7) + " " + space[k].unit;
    if (e.ok) StderrProgress().Line(Printf("evaluation %2zu: %s -> cost %.4g (%.1f s)", count, values.c_str(), e.cost, e.seconds));
    else if (e.failed_rank >= 0 && farm::WorldSize() > 1)
      StderrProgress().Line(Printf("evaluation %2zu: %s -> infeasible (the run failed on rank %d): %s", count, values.c_str(),
                                   e.failed_rank, e.failure.c_str()));
    else StderrProgress().Line(Printf("evaluation %2zu: %s -> infeasible: %s", count, values.c_str(), e.failure.c_str()));
  };
  return p;
}

namespace {

// "name = value +- sigma unit", or without the 1-sigma when it is unavailable (NaN).
std::string Fitted(const FitRun& run, std::size_t k) {
  const double v = run.result.values[k], s = run.result.sigma[k];
  const std::string& unit = run.space[k].unit;
  return run.space[k].name + " = " + (std::isnan(s) ? Printf("%.4g %s (1-sigma unavailable)", v, unit.c_str())
                                                    : Printf("%.4g +- %.2g %s", v, s, unit.c_str()));
}

}  // namespace

void WriteFitPlot(engine::OutputFolder& folder, const std::string& sub, const FitRun& run) {
  std::ostringstream title;
  for (std::size_t k = 0; k < run.result.values.size(); ++k) title << (k ? ", " : "") << Fitted(run, k);
  const std::string why = RenderGnuplot(
      folder, sub + "fit",
      "set title '" + title.str() + "'\nset xlabel 'dL/D [-]'\nset ylabel 'sigma_1 [MPa]'\n"
      "plot 'fit_curve.csv' using 1:($2-$3):($2+$3) with filledcurves fc rgb '#c8d8f0' title 'data mean +- sd', "
      "'' using 1:2 with lines lw 2 lc rgb '#2050a0' title 'data mean', '' using 1:5 with lines lw 2 lc rgb '#c03020' "
      "title 'fitted DEM'\n");
  if (!why.empty()) StderrProgress().Line("agglofit fit: warning: no PNG: " + why);
}

void PrintFit(const FitRun& run, const std::string& out) {
  const FitResult& r = run.result;
  for (std::size_t k = 0; k < r.values.size(); ++k) std::printf("%s\n", Fitted(run, k).c_str());
  if (!r.sigma_unavailable.empty()) std::printf("1-sigma unavailable: %s\n", r.sigma_unavailable.c_str());
  std::printf("%zu evaluations (%zu DEM runs, %zu infeasible) in %.1f s; %s; residual RMS %.3f (pre-peak %.3f, post-peak %.3f)\n",
              r.evaluations, r.simulations, r.infeasible, r.seconds, r.termination.c_str(), r.rms, r.rms_pre_peak,
              r.rms_post_peak);
  std::printf("outputs in %s: fit.json, fit_curve.csv, fit.png, evaluations.jsonl\n", out.c_str());
}

}  // namespace

std::vector<std::string> FitOutputs() {
  return {"fit.json", "fit_curve.csv", "fit.gp", "fit.png", kEvaluationLog};
}

FitRun RunAndReportFit(FitJob job, engine::OutputFolder& folder, const std::string& sub) {
  job.log_path = folder.Path(sub + kEvaluationLog);
  job.progress = StderrFitProgress(job.cache);
  FitRun run = RunFitJob(job);
  folder.Record(sub + kEvaluationLog);
  folder.Write(sub + "fit.json", run.json.dump(2) + "\n");
  folder.Write(sub + "fit_curve.csv", FitCurveCsv(run));
  WriteFitPlot(folder, sub, run);
  PrintFit(run, sub.empty() ? folder.dir() : folder.dir() + "/" + sub.substr(0, sub.size() - 1));
  return run;
}

}  // namespace agglofit::app
