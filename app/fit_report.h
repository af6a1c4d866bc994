#pragma once
// A fit as the command line shows it (fit, characterise, table): progress and warnings on stderr,
// fit.json / fit_curve.csv / fit.png in the output folder, the fitted values on stdout.
#include <string>

#include "agglofit/calibration/fit_run.h"

namespace agglofit::app {

// Tablet preparation reported on stderr ("preparing N tablets ...", replaced seeds, the stage line).
calibration::PreparationProgress StderrPreparation(const std::string& cache);

// Runs the job with its progress on stderr and its evaluation log in `out`, then writes and prints
// its results there.
calibration::FitRun RunAndReportFit(calibration::FitJob job, const std::string& out);

}  // namespace agglofit::app
