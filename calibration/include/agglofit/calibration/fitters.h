#pragma once
// Two fitters on the same Objective (objective.h), in normalised coordinates u in [0, 1]^n:
//  - NLopt: a small global stage (DIRECT-L) over the box, then BOBYQA (derivative-free, bounded)
//    from the best point found, on the sum of squared residuals. Its first step is large (1/3 of the
//    box): the objective is rugged at the 1 % scale (the order in which bonds break changes with any
//    parameter), and a quadratic model over wide steps sees its trend, not that noise;
//  - Ceres: Levenberg-Marquardt on the residual vector with forward differences whose step (in u,
//    default 0.03, i.e. 3 % of the log range) is far above the simulator's round-off and event
//    noise; the 1-sigma uncertainties come from ceres::Covariance at the solution.
// Both stop at a budget of DEM evaluations and report it, the wall time and the reason they stopped.
#include <nlohmann/json.hpp>

#include <Eigen/Dense>
#include <optional>

#include <string>
#include <vector>

#include "agglofit/calibration/objective.h"

namespace agglofit::calibration {

struct FitOptions {
  // Ceres by default: the cost is a narrow valley oblique to the axes (sigma_c rises with E_b along
  // it), which Levenberg-Marquardt follows from the residuals' slopes, while BOBYQA's first model, built
  // from steps along the axes, does not see it (README, "Calibration": the same-packing and blind-twin
  // fits with both).
  std::string method = "ceres";        // "ceres" | "nlopt"
  // Distinct parameter points, each counted when the fit first asks for it, whether it runs or comes
  // from the log: a fit rerun on its log takes the same steps, with no run for what the log holds.
  std::size_t max_evaluations = 20;
  // NLopt's DIRECT-L stage (0: none). The default, 2n + 1 for the two default parameters, is DIRECT's
  // first sweep: the centre and +-1/3 along each axis. Those are also BOBYQA's first interpolation
  // points when it starts from the centre with its default step, so the sweep costs nothing then.
  std::size_t global_evaluations = 5;
  std::string local = "bobyqa";        // NLopt's local stage: bobyqa | sbplx | cobyla | neldermead
  double initial_step = 1.0 / 3.0;     // NLopt's local stage: first step in u
  double step = 0.03;                  // finite-difference step in u (Ceres, and the NLopt uncertainty)
  std::vector<double> start;           // [unit]; empty: the centre of the box in u
  double tolerance = 2e-3;             // on u: stop when the step is below it
};

struct FitResult {
  std::vector<double> values, sigma;   // [unit], 1-sigma; NaN (null in JSON) when unavailable
  std::vector<std::vector<double>> covariance;  // [unit^2]; empty when unavailable
  std::string sigma_unavailable;       // why there is no covariance, or no 1-sigma for some parameters ("" when all have one)
  double cost = 0.0;                   // sum of squared weighted residuals
  double rms = 0.0;                    // RMS of the weighted residuals
  double rms_pre_peak = 0.0, rms_post_peak = 0.0;  // split at the data's peak
  std::size_t evaluations = 0;         // distinct points evaluated (log reloads included)
  std::size_t simulations = 0;         // DEM runs made by this fit
  std::size_t infeasible = 0;
  double seconds = 0.0;
  std::string method, termination;
  nlohmann::json ToJson(const ParameterSpace& space) const;
};

FitResult Fit(Objective& objective, const FitOptions& options);

// The forward-difference Jacobian of the weighted residuals in u (rows: residuals, columns: the
// space's parameters) at `values`, with the step the fitters' 1-sigma uses: after a fit with that step
// its points are cached. Empty when the point or a step is infeasible.
std::optional<Eigen::MatrixXd> ResidualJacobian(Objective& objective, const std::vector<double>& values,
                                                double step = FitOptions{}.step);

}  // namespace agglofit::calibration
