#pragma once
// One fit as the command line runs it (fit, characterise, table): curves in, tablets prepared,
// the objective logged, the fitter run, fit.json / fit_curve.csv / fit.png written.
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "agglofit/calibration/fitters.h"

namespace agglofit::app {

struct FitCommandOptions {
  std::string config, out = "out/fit", cache = "out/tablets";
  std::vector<std::string> curves, sets;
  std::vector<std::string> parameters{"E_b", "sigma_c"};
  std::vector<std::uint64_t> tablet_seeds{1};
  std::size_t tablets = 0;  // > 0: this many packings from seed 1 on (failing seeds replaced), not tablet_seeds
  calibration::FitOptions fit;
  double radius_m = 0.0, thickness_m = 0.0;
  std::size_t grid_points = 60;
};

struct FitOutcome {
  calibration::FitResult result;
  calibration::CurveSet data;
  std::vector<protocol::CurveRow> fitted;  // full-resolution curve of the first tablet at the fitted values
  nlohmann::json json;           // what fit.json holds
};

// Runs the fit and writes its outputs to o.out; with full_curve, also simulates the fitted curve of
// the first tablet at full resolution (one more DEM run).
FitOutcome RunFit(const FitCommandOptions& o, bool full_curve = false);

}  // namespace agglofit::app
