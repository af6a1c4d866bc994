#pragma once
// What `agglofit gap` leaves in its folder: report.html (report_html.h), gap.json, gap.md, and the plots with their CSV data
// (gap_curves: the data with the base fit and the best refit; gap_regions: the misfit share by region
// before and after; gap_ranking: each candidate's screening and refit evidence).
#include <string>

#include "agglofit/calibration/gap/diagnosis.h"

namespace agglofit::app {

void WriteGapOutputs(const std::string& dir, const calibration::gap::GapResult& result);

}  // namespace agglofit::app
