#pragma once
// The engine as an objective function of the bond parameters.
//
// One evaluation forms bonds on each prepared tablet (a relaxation checkpoint: one per compaction
// pressure, N and packing seed) and runs only the diametral stage, stopped once dL/D has passed the
// window that the data covers. Residuals, one per grid point:
//   r_k = (mean over tablets of sigma_sim(x_k) - mean_k) / w_k,  w_k = max(sd_k, floor_fraction x max(mean)),
// so a single replicate (sd = 0) is weighted by the floor. The simulated side is an ensemble mean
// like the data: the mean of curves whose peaks sit at different strains is rounder and lower than
// any one of them, and matching it with single curves pulls the fit towards ductile parameters. A simulation that fails (unstable, no
// contact) is an infeasible point: recorded, returned as such, and the fit goes on.
// Evaluations are cached by their exact parameter vector and appended to a JSON-lines log; a new
// objective with the same fingerprint (scenario, data, parameter space) reloads the log, so an
// interrupted fit resumes without rerunning finished evaluations.
#include <nlohmann/json.hpp>

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "agglofit/calibration/curves.h"
#include "agglofit/calibration/parameter_space.h"
#include "agglofit/engine/protocol/protocol.h"

namespace agglofit::calibration {

struct Evaluation {
  std::vector<double> values;      // [unit of each parameter]
  bool ok = false;
  std::string failure;             // why not ok
  std::vector<double> residuals;   // weighted, per grid point (ensemble mean of the tablets)
  std::vector<double> simulated;   // sigma_1 [Pa] at the grid, tablet after tablet (concatenated)
  double cost = 0.0;               // sum of squared residuals
  double seconds = 0.0;
  bool from_log = false;
};

struct ObjectiveOptions {
  double floor_fraction = 0.02;    // weight floor, a fraction of the peak of the mean curve
  double window_margin = 0.002;    // run to dL/D = end of the data + this
  std::string log_path;            // JSON lines; empty: no log
  std::function<void(const Evaluation&, std::size_t)> on_evaluation;  // progress (evaluation, count)
};

// A relaxed tablet to run the diametral stage on.
struct Tablet {
  std::string checkpoint;          // its relaxation checkpoint
  engine::ProtocolCheckpoint state;
};

// Runs the protocol up to relaxation for the scenario and seed, or reuses the checkpoint that an
// earlier call left in cache_dir (keyed by the settings the first four stages use).
Tablet PrepareTablet(const nlohmann::json& scenario, std::uint64_t seed, const std::string& cache_dir,
                     const engine::ProtocolOptions::Progress& progress = {});

class CurveObjective {
 public:
  CurveObjective(nlohmann::json scenario, std::vector<Tablet> tablets, CurveSet data, ParameterSpace space,
                 ObjectiveOptions options = {});

  const Evaluation& Evaluate(const std::vector<double>& values);
  bool Cached(const std::vector<double>& values) const { return cache_.count(values) > 0; }
  std::size_t residual_count() const { return data_.grid.size(); }
  std::size_t tablet_count() const { return tablets_.size(); }
  std::size_t simulations() const { return simulations_; }     // DEM runs in this process
  std::size_t evaluations() const { return cache_.size(); }    // distinct points, log included
  const ParameterSpace& space() const { return space_; }
  const CurveSet& data() const { return data_; }
  const std::vector<double>& weights() const { return weights_; }
  // The ensemble mean of the simulated tablets at the grid, from an evaluation.
  std::vector<double> SimulatedMean(const Evaluation& e) const;
  // The simulated curve (full resolution) of the first tablet at the given values.
  std::vector<engine::CurveRow> Curve(const std::vector<double>& values);

 private:
  engine::ProtocolResult Simulate(const std::vector<double>& values, std::size_t tablet, double max_dLD);
  void LoadLog();
  void AppendLog(const Evaluation& e) const;

  nlohmann::json scenario_;
  std::vector<Tablet> tablets_;
  CurveSet data_;
  ParameterSpace space_;
  ObjectiveOptions options_;
  std::vector<double> weights_;
  std::string fingerprint_;
  std::map<std::vector<double>, Evaluation> cache_;
  std::size_t simulations_ = 0;
};

}  // namespace agglofit::calibration
