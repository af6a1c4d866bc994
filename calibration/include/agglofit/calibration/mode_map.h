#pragma once
// The paper's mode map at 153 MPa (Horabik et al. 2020, Sec. 4.1.4, Fig. 7b, and Sec. 4.1.6): the
// breakage mode as a region of the plane (sigma_c/E_b, E_b/E), E the particles' Young's modulus. Its
// thresholds are read from the paper's facts (data/paper_facts.json, mode_map_153_MPa), not written here.
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "agglofit/calibration/fit_run.h"
#include "agglofit/calibration/paper_table.h"

namespace agglofit::calibration {

struct ModeMap {
  double semi_brittle_below = 0;          // sigma_c/E_b [-]: semi-brittle below
  double ductile_above = 0;               // sigma_c/E_b [-]: ductile above (between: transition)
  double brittle_below = 0;               // sigma_c/E_b [-]: brittle below, when also ...
  double brittle_E_b_over_E_at_least = 0; // ... E_b/E [-] is at least this
  double particle_E_MPa = 0;              // E (table_1.particles.youngs_modulus_MPa) [MPa]
};

// Reads the thresholds and E; a missing or non-numeric value is an error naming `file` and its path.
ModeMap ReadModeMap(const nlohmann::json& facts, const std::string& file);

// The region of a point, as a label that states its bounds, e.g. "ductile (sigma_c/E_b > 0.15)".
std::string MapRegion(const ModeMap& map, double sigma_c_over_E_b, double E_b_over_E);

struct MapPoint {
  std::string name, mode;
  double sigma_c_over_E_b = 0, sigma_c_over_E_b_sd = 0;  // [-]
  double E_b_over_E = 0, E_b_over_E_sd = 0;              // [-]
};

// The paper's variants at the middle of their reported E_b and sigma_c (no spread).
std::vector<MapPoint> PaperVariantsOnMap(const ModeMap& map, const std::vector<PaperVariant>& variants);

// A fitted material with its 1-sigma; the ratio's spread propagates both sigmas and their covariance
// to first order: (sd_r / r)^2 = (sd_E / E_b)^2 + (sd_s / sigma_c)^2 - 2 cov / (E_b sigma_c).
MapPoint FitOnMap(const ModeMap& map, const FitRun& fit, const std::string& name, const std::string& mode);

}  // namespace agglofit::calibration
