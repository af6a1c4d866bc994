#pragma once
// A fit as the command line shows it (fit, characterise, table): progress and warnings on stderr,
// fit.json / fit_curve.csv / fit.png in the output folder, the fitted values on stdout.
#include <string>
#include <vector>

#include "agglofit/calibration/fit_run.h"
#include "agglofit/engine/output_folder.h"

namespace agglofit::app {

// Tablet preparation reported on stderr ("preparing N tablets ...", replaced seeds, the stage line).
calibration::PreparationProgress StderrPreparation(const std::string& cache);

// The files a fit writes (names under its folder) and the one a rerun resumes from.
std::vector<std::string> FitOutputs();
inline constexpr const char* kEvaluationLog = "evaluations.jsonl";

// Runs the job with its progress on stderr and its evaluation log in the folder's subfolder `sub`
// ("" or e.g. "fit_1/"), then writes and prints its results there.
calibration::FitRun RunAndReportFit(calibration::FitJob job, engine::OutputFolder& folder, const std::string& sub = "");

}  // namespace agglofit::app
