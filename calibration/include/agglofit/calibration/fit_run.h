#pragma once
// One fit as the commands run it (fit, characterise, table): the curves read and resampled, the
// tablets prepared, the objective built over them with its evaluation log, the fitter run, and what
// fit.json reports. Progress and warnings go out through callbacks as they happen; files other than
// the evaluation log are the caller's to write.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "agglofit/calibration/curves.h"
#include "agglofit/calibration/fitters.h"
#include "agglofit/calibration/objective.h"
#include "agglofit/calibration/parameter_space.h"

namespace agglofit::calibration {

// What preparing several packings reports (each callback may be empty).
struct PreparationProgress {
  std::function<void(std::size_t count, std::size_t side)> one_per_thread;  // `side` of the `count` tablets are prepared one per thread
  std::function<void(std::uint64_t seed, const std::string& why)> seed_replaced;
  protocol::ProtocolOptions::Progress stage;              // stages 1-4 of one tablet
  std::function<bool()> interrupted;                      // stop it (PrepareTablets; synth's runs too)
};

// `count` tablets from packing seed `first_seed` on (PrepareTablets), reporting through `progress`.
std::vector<Tablet> PreparePackings(const nlohmann::json& scenario, std::uint64_t first_seed, std::size_t count,
                                    const std::string& cache_dir, const PreparationProgress& progress);

struct FitProgress {
  PreparationProgress preparation;
  std::function<void(const std::string& warning)> warning;
  std::function<void(const std::string& what)> note;  // a step of the fit's own (the start moved off the plateau)
  std::function<void(std::uint64_t seed, const std::string& checkpoint)> tablet_ready;
  std::function<void(std::size_t reloaded, const std::string& log_path)> resumed;
  std::function<void(const Evaluation& e, std::size_t count, const ParameterSpace& space)> evaluation;
};

struct FitJob {
  nlohmann::json scenario;                         // as given (overrides applied), reported in fit.json
  std::vector<std::string> curves;                 // curve CSV files
  TabletSize tablet_size;                          // for displacement/force curves
  std::size_t grid_points = 60;
  std::vector<std::string> parameters{"E_b", "sigma_c"};  // ParameterSpace::Make items
  // The tablets: `tablets` packings from seed 1 on (failing seeds replaced), or the seeds listed; with
  // neither, as many packings as there are replicate curves (like with like: the simulated mean then
  // averages as many packings as the data mean).
  std::vector<std::uint64_t> tablet_seeds;
  std::size_t tablets = 0;
  std::string cache = "out/tablets";
  std::string log_path;                            // evaluations.jsonl; its folder must exist
  FitOptions fit;
  // A start on the plateau of unbroken bonds is moved off it first by lowering the bond strengths, on
  // at most this many evaluations (plateau_restart.h); 0: the fit starts where it is told.
  std::size_t plateau_start_evaluations = 4;
  // A fit that ends on the plateau of unbroken bonds restarts from the best point that breaks with a
  // Levenberg-Marquardt descent, on this many evaluations more (plateau_restart.h); 0: no restart.
  std::size_t plateau_restart_evaluations = 12;
  bool full_curve = false;                         // also simulate the fitted curve at full resolution
  FitProgress progress;
  // Called with the data once read, before any tablet is prepared: a caller that needs more of the
  // data than the fit (characterise classifies its mean) refuses it here, not after the fit.
  std::function<void(const CurveSet& data)> check_data;
};

struct FitRun {
  FitResult result;
  ParameterSpace space;
  CurveSet data;
  std::vector<double> weights;                     // [Pa], per grid point
  std::vector<double> fitted_mean;                 // [Pa], the tablets' mean at the grid, at the fitted values
  std::vector<protocol::CurveRow> fitted_curve;    // with full_curve: the first tablet at the fitted values
  nlohmann::json json;                             // what fit.json holds
};

// Reads and checks every curve, checks that the parameters apply to the scenario (at their bounds),
// and only then prepares the tablets and fits.
FitRun RunFitJob(const FitJob& job);

// fit_curve.csv: per grid point, the data's mean and sd, the residual weight and the fit [MPa].
std::string FitCurveCsv(const FitRun& run);

}  // namespace agglofit::calibration
