#pragma once
// What `agglofit gap` leaves in its folder: report.html (report_html.h), gap.json, gap.md, and the plots with their CSV data
// (gap_curves: the data with the base fit and the best refit; gap_regions: the misfit share by region
// before and after; gap_ranking: each candidate's screening and refit evidence).
#include <string>
#include <vector>

#include "agglofit/calibration/gap/diagnosis.h"
#include "agglofit/engine/output_folder.h"

namespace agglofit::app {

// The names WriteGapOutputs writes (in its subfolder).
std::vector<std::string> GapOutputs();

// Writes them into the folder's subfolder `sub` ("" or e.g. "case_1/").
void WriteGapOutputs(engine::OutputFolder& folder, const std::string& sub, const calibration::gap::GapResult& result);

}  // namespace agglofit::app
