#pragma once
// The paper's six variants (Horabik et al. 2020, Sec. 4.1.6, Fig. 9) beside ours, on one or more relaxed
// tablets (packings; every point runs on each, sigma_f is their mean and the mode their combined call):
//  (a) forward: sigma_f and the breakage mode simulated at the paper's E_b and sigma_c (the middle of
//      a reported range);
//  (b) inverse: the cells of an (E_b, sigma_c) grid whose simulated sigma_f lies within the reported
//      sigma_f +- sd and whose mode matches the reported one; whether the paper's point lies in that
//      region (inside the box the consistent cells span, widened by half a grid step);
//  (c) fitted: where the table's config lists curves for a variant, E_b and sigma_c fitted to them.
// Each forward or grid point costs one diametral compression.
//
// The table's config (JSON; every key optional):
//   {"scenario": {...} or "path.json",            the protocol (default: the default scenario)
//    "facts": "data/paper_facts.json",
//    "tablet_seed": 1, or "tablet_seeds": [1, 2, 3]  the packings (not both keys)
//    "rule": "rule.json" or {...},                 the breakage rule (breakage_rule.h; default: shipped)
//    "grid": {"E_b_MPa": [...], "sigma_c_MPa": [...]},
//    "fits": {"PS": {"curves": ["a.csv", ...], "method": "ceres", "label": "synthetic twins",
//                    "parameters": ["E_b", "sigma_c", ...] (as fit --parameters; E_b and sigma_c included)}}}
#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "agglofit/calibration/breakage_mode.h"
#include "agglofit/calibration/fit_run.h"
#include "agglofit/protocol/scenario_file.h"

namespace agglofit::calibration {

// One variant of data/paper_facts.json's variants_153_MPa.
struct PaperVariant {
  std::string name, mode;
  double sigma_f = 0, sigma_f_sd = 0;                              // [MPa], lab
  double E_b_lo = 0, E_b_hi = 0, sigma_c_lo = 0, sigma_c_hi = 0;  // [MPa], the paper's fit
  double E_b() const { return 0.5 * (E_b_lo + E_b_hi); }
  double sigma_c() const { return 0.5 * (sigma_c_lo + sigma_c_hi); }
};

std::vector<PaperVariant> ReadPaperVariants(const nlohmann::json& facts, const std::string& file = "");

// One simulated point of the table.
struct TablePoint {
  double E_b = 0, sigma_c = 0;  // [MPa]
  double sigma_f = 0;           // [MPa], the mean over the packings
  std::string mode;             // ToString(BreakageMode), the packings' combined call
  double sigma_f_sd = 0;        // [MPa], the packings' sample sd (0 for one packing)
};

// Whether a simulated mode agrees with the paper's label; "semi-brittle (some brittle)" admits both.
bool ModeAgrees(const std::string& paper, const std::string& ours);

struct Inverse {
  std::vector<TablePoint> consistent;
  double E_b_lo = 0, E_b_hi = 0, sigma_c_lo = 0, sigma_c_hi = 0;  // [MPa], the consistent cells' box
  bool paper_inside = false;
};

// The grid cells consistent with a variant; the paper's point is inside when it lies in their box
// widened by half a grid step (log_step_*: the grid's step in ln) on each side.
Inverse InvertOnGrid(const PaperVariant& v, const std::vector<TablePoint>& grid, double log_step_e, double log_step_s);

// The step in ln of a geometric grid (its first two values); 0 for a single value.
double LogStep(const std::vector<double>& xs);

// A variant's fit, as the config lists it.
struct TableFit {
  std::vector<std::string> curves;
  std::string method = "ceres";
  std::string label = "curves";
  std::vector<std::string> parameters{"E_b", "sigma_c"};
};

struct PaperTableJob {
  nlohmann::json scenario;  // the protocol, overrides applied
  std::vector<PaperVariant> variants;
  std::vector<double> grid_E_b{25, 50, 100, 200, 400, 800};             // [MPa]
  std::vector<double> grid_sigma_c{5, 7.5, 11.25, 16.9, 25.3, 38};      // [MPa]
  std::vector<std::uint64_t> tablet_seeds{1};
  BreakageRule rule;
  std::map<std::string, TableFit> fits;  // by variant name
  std::string cache = "out/tablets";
  std::function<void(const PaperVariant& v, const TablePoint& p)> on_forward;
  std::function<void(std::size_t done, std::size_t total, const TablePoint& p)> on_grid_point;
  std::function<void(const std::vector<TablePoint>& grid)> on_grid_done;  // before the fits, which take long
  // Runs variant k's fit (the caller sets its log and writes its outputs); needed when fits is not empty.
  std::function<FitRun(std::size_t k, const PaperVariant& v, FitJob job)> run_fit;
};

// The table's config read into a job (scenario aside: see TableScenario). Errors name `file`.
PaperTableJob ReadPaperTableJob(const nlohmann::json& config, const std::string& file);
// Where the table's scenario comes from: its "scenario" (an object, or the path of a JSON file) named
// "<file>: $.scenario"; none without a config file.
std::optional<protocol::ScenarioFallback> TableScenario(const nlohmann::json& config, const std::string& file);

// E_b and sigma_c of a fit with their 1-sigma [MPa], read by name.
struct FittedBond {
  double E_b = 0, E_b_sd = 0, sigma_c = 0, sigma_c_sd = 0;
};
// Whether a fit of these parameters reports both E_b and sigma_c.
bool FitsBond(const ParameterSpace& space);
FittedBond FittedBondOf(const FitRun& run);

struct PaperTableRow {
  PaperVariant paper;
  TablePoint forward;
  Inverse inverse;
  std::optional<FitRun> fit;
  std::string fit_label;
};

struct PaperTable {
  std::vector<PaperTableRow> rows;
  std::vector<TablePoint> grid;  // E_b outer, sigma_c inner
  std::size_t runs = 0;          // diametral compressions
};

PaperTable RunPaperTable(const PaperTableJob& job);

}  // namespace agglofit::calibration
