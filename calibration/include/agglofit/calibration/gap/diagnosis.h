#pragma once
// The gap diagnosis: where a fitted base model misses the data, which effect of the library
// (protocol/effects/effect.h) causes it, and how far the gap shrinks once that effect is added, also
// on data the fit did not see.
//
//  1. Base fit of E_b and sigma_c (Ceres) on the fitted data: every condition but the held-out one,
//     or, with a single condition, every replicate but the held-out ones (every third, the last of
//     each three). The tablets of a condition are as many packings as its fitted replicates.
//  2. Localisation (regions.h): the base misfit split by curve region and by condition, shares of
//     the total weighted squared residual, signs.
//  3. Screening (attribution.h): each candidate effect switched on at its probe strength
//     (EffectSpec::probe) at the base fit, one DEM evaluation each; what its signature explains beyond
//     E_b and sigma_c, against what the same signature explains of packing noise alone (the scatter
//     covariance S of the fit): z = (delta - tr(P S)) / sqrt(2 tr((P S)^2)). An effect whose
//     least-squares step is negative (the data want the opposite of switching it on) is not refitted.
//  4. Refit of the best `refit_candidates` screened effects (z above `screen_z`), E_b, sigma_c and the
//     effect's diagnosed parameters together (Ceres, from the base fit and the probe).
//  5. Held-out check: the weighted RMS of the held-out data at the base fit and at each refit.
//  6. Verdict: the refitted effect with the largest drop z (the refit's drop of the squared residual
//     against the same noise level), if that z is at least `verdict_z`, its held-out gap shrinks, it
//     removes at least `min_shrink` of the fitted weighted RMS misfit, and it is not a consequence of
//     noise. Otherwise "none", with the residual pattern (and the best refit's shrink, if it had one).
// A probe at which the runs fail (a tablet too weak to be seated, say) is retried twice, each time
// with the effect's parameters halfway towards the values that switch it off
// (EffectParameter::off_value), where the effect declares them.
// Every DEM evaluation goes through the evaluation log, so a rerun resumes.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "agglofit/calibration/curves.h"
#include "agglofit/protocol/effects/effect.h"

namespace agglofit::calibration::gap {

// One test condition: its curves and how its scenario differs from the base scenario.
struct Condition {
  std::string name;
  nlohmann::json set = nlohmann::json::object();  // dotted scenario key -> value
  std::vector<std::string> curves;
};

// conditions.json:
//   {"conditions": [{"name": "38MPa", "set": {"compaction.sigma_z_Pa": 38e6}, "curves": ["a.csv", ...]},
//                   ...],
//    "held_out": "38MPa"}            (optional: the condition the diagnosis does not fit; default the last)
// Curve paths are relative to the file's folder. With `curves` given (the command line's --curves),
// each condition's curves must be among them and each of them in one condition. Throws
// std::invalid_argument naming the file, the JSON path and what was expected.
struct ConditionsFile {
  std::vector<Condition> conditions;
  std::string held_out;
};
ConditionsFile ReadConditions(const std::string& path, const std::vector<std::string>& curves = {});
// The same file without curves: the conditions of gap-check's made cases (harness.h), each its name
// and settings. A condition that lists curves is an error.
ConditionsFile ReadConditionSettings(const std::string& path);

// The base scenario with a condition's settings applied.
nlohmann::json ConditionScenario(const nlohmann::json& base, const Condition& c);

// With a single condition, the replicates the diagnosis holds out (indices): every third (the last of
// each three); of two, the second; of one, none.
std::vector<std::size_t> HeldReplicates(std::size_t R);

// A JSON file of the diagnosis (conditions.json, a case's truth.json or scenario.json), read by the
// engine's path-precise reader (duplicate keys, depth, syntax named by file and JSON path); its
// errors as std::invalid_argument.
nlohmann::json ReadGapJson(const std::string& path);

struct GapJob {
  nlohmann::json scenario;                 // the base scenario (overrides applied)
  std::vector<Condition> conditions;       // at least one
  std::string held_out;                    // a condition's name; empty: the last of several
  std::vector<std::string> candidates;     // effect names; empty: the whole registry
  std::size_t grid_points = 40;
  std::size_t base_evaluations = 14;       // Ceres budget of the base fit
  std::size_t refit_candidates = 2;
  std::size_t refit_evaluations = 12;      // Ceres budget of each refit
  double screen_z = 1.0;                   // screening: refit only above this noise z
  double verdict_z = 3.0;                  // verdict: the refit's drop must lie this far above noise
  // ... and shrink the fitted weighted RMS misfit by at least this share: with several conditions
  // the noise is small against a large gap, and an effect removing a few per cent of it stands out
  // of the noise without explaining the gap (the paper's pressure gap, README).
  double min_shrink = 0.25;
  std::vector<std::uint64_t> tablet_seeds; // the packings of every condition; empty: 1 .. fitted replicates
  std::string cache = "out/tablets";
  std::string log_path;                    // evaluations.jsonl (all objectives share it); empty: none
  // What the outputs call a curve file read from a copy (a gap-check case another MPI rank reads from
  // its scratch folder): the path read -> the path it is a copy of. A path not in it is its own name.
  std::map<std::string, std::string> curve_names;
  // Progress lines, and each run that failed (its point is infeasible and the diagnosis goes on): the
  // condition, the parameters, the rank it ran on, the tablet and its packing seed.
  std::function<void(const std::string&)> progress;
};

// What gap.json holds (the command writes it), and the curves the plots need.
struct GapResult {
  nlohmann::json json;
  struct CurvePlot {
    std::string condition;
    bool held_out = false;
    std::vector<double> dLD, data_mean, data_sd, base, best;  // [MPa]; best empty without a verdict
  };
  std::vector<CurvePlot> curves;
};

// Throws std::invalid_argument for an unknown effect name (listing the known ones), a condition
// without curves, a held_out that names no condition.
GapResult RunGap(const GapJob& job);

// The weighted RMS misfit that one given model leaves, with no fit, on the data and tablets the
// diagnosis of `job` uses: on the fitted data and on the held-out data (the diagnosis's weights, so it
// compares with its base fit and refits). The model is the job's scenario with `effects` as its
// "effects" object (each effect name -> its settings; empty: the base model) at E_b and sigma_c =
// tau_c `base_values` [MPa]. The scorer's reference (harness.h: the model that made a case): what
// the right physics leaves is the packing noise, which no refit can be asked to remove. Its runs go
// through the job's evaluation log.
struct ModelMisfit {
  bool ok = false;
  std::string failure;              // when a run failed
  double fitted = 0.0;
  std::optional<double> held_out;   // none when nothing is held out (or its runs failed)
};
ModelMisfit MisfitOfModel(const GapJob& job, const nlohmann::json& effects, const std::vector<double>& base_values);

// The verdict's rule (step 6), apart from the runs that feed it: among the refits with drop_z >=
// verdict_z whose held-out misfit shrinks, the one with the largest excess drop, if its fitted
// shrink reaches min_shrink (`best`); otherwise none, and the best of those below min_shrink is
// `small` (the report names it). Indices into `outcomes`, -1 for none.
struct RefitOutcome {
  bool refitted = false;
  double drop_z = 0.0;           // the refit's drop of the squared misfit against the noise, in sd
  double excess_drop = 0.0;      // that drop less what noise would let the added parameters remove
  double shrink_fitted = 0.0;    // 1 - weighted RMS after / before, on the fitted data
  bool held_out_shrinks = true;  // the held-out misfit fell (true when nothing is held out)
};
struct VerdictChoice {
  int best = -1, small = -1;
};
VerdictChoice ChooseVerdict(const std::vector<RefitOutcome>& outcomes, const GapJob& job);

// A probe point (the base parameters, then the effect's diagnosed ones) one step weaker: each
// diagnosed parameter that declares an off value halfway towards it. Empty when none declares one.
std::vector<double> WeakerProbe(const protocol::EffectSpec& spec, const std::vector<double>& probe, std::size_t base_parameters);

// The verdict paragraph of gap.md and report.html, as plain text: a headline (which effect, or none)
// and the sentences that back it (how far the gap shrinks, the noise, the fitted parameters).
struct GapVerdictText {
  std::string headline, body;
};
GapVerdictText GapVerdict(const nlohmann::json& gap);

// gap.md: the verdict paragraph first, then the regions, the ranking and the held-out check.
std::string GapMarkdown(const nlohmann::json& gap);

}  // namespace agglofit::calibration::gap
