#pragma once
// The withheld-effect harness of the gap diagnosis (`agglofit gap-check`): "lab" curves made with one
// effect switched on at a hidden strength (or none), on packings other than the diagnosis's own, are
// diagnosed blind, and the verdicts are scored against the truth.
//
// A case folder (data/README.md, "Gap-check cases"): its curves (*.csv, the format of `fit`), an
// optional conditions.json (diagnosis.h), an optional scenario.json (the scenario to diagnose with),
// and truth.json, {"effect": "<registry name>" | "none" | "unknown", "parameters": {"<key>": value},
// "base": {"E_b_MPa": ..., "sigma_c_MPa": ...}} ("base" optional), which only the scorer reads. With
// "base" the scorer also evaluates the model that made the data, without a fit, on the diagnosis's
// tablets (MisfitOfModel, diagnosis.h): the gap that the right physics itself leaves, the packing
// noise, beside what the diagnosis removed.
//
// Made cases: E_b = 220 and sigma_c = tau_c = 12 MPa (the paper's PS fit) on `replicates` packings from
// seed lab_first_seed on; a packing whose baseline curve fails the seating check (platen forces apart
// by more than 10 % or a fall of more than 10 % of the peak before it: a tablet that slid or rolled,
// which a lab would discard) is replaced by the next seed. Each effect gets `strengths` hidden
// strengths, drawn from `seed` in equal slices of its range (HiddenRange), so they differ.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "agglofit/calibration/gap/diagnosis.h"
#include "agglofit/engine/output_folder.h"

namespace agglofit::calibration::gap {

// The harness's tablets: 1,000 particles at 153 MPa with faster piston and platens (4e-3 m/s),
// the test suite's twin tablets, every curve run to dL/D 0.07 (no stop after the peak, so that every
// replicate covers the post-peak window).
nlohmann::json HarnessScenario();

// The effects the made cases withhold by default: the six whose signature a single condition shows.
std::vector<std::string> DefaultHarnessEffects();

struct HarnessJob {
  GapJob diagnosis;                  // scenario and budgets; the conditions come from each case
  std::vector<std::string> effects;  // withheld in the made cases; empty: DefaultHarnessEffects()
  std::size_t strengths = 2, null_cases = 4, replicates = 9;  // 6 fitted, 3 held out
  std::uint64_t seed = 1;            // of the hidden strengths
  std::uint64_t lab_first_seed = 101;
  std::uint64_t seeds_per_case = 40;  // case k draws its packings from lab_first_seed + k seeds_per_case on
  // Test conditions of the made cases, each its name and scenario settings (curves empty; e.g. a
  // compaction pressure). With them every case gets `replicates` lab curves per condition, on
  // packings of their own (condition c of n from seeds_per_case / n x c on within the case's seeds),
  // and a conditions.json: the diagnosis fits every condition but `held_out` (default the last) and
  // scores on that one. A relative hidden range is relative to the first condition's probe.
  // Empty: one condition, every third replicate held out.
  std::vector<Condition> conditions;
  std::string held_out;
  std::string out;  // ScoreCases: OUT, each case's log in OUT/<case>/ (RunHarness: its folder)
  std::function<void(const std::string&)> progress;
};

// How far a made case's hidden effect moves its lab curves, in the units of the diagnosis's weighted
// misfit. Per fitted condition, the mean over packings of (the curve with the effect - the same
// packing's curve without it) on the diagnosis's grid of the curves with it, over their weight
// max(replicate sd, 2 % of the mean's peak) (objective.h); `shift` is its RMS over the grid points of
// every condition. `noise` is what the same units give the difference of two means of R fitted curves
// of different packings (the data and the diagnosis's tablets), sqrt(2 / R), and `ratio` = shift /
// noise. Below about 1 the effect moves the curves less than packing noise moves the comparison,
// before E_b and sigma_c absorb any of it: no diagnosis can name it from these data.
// `with[c]` and `without[c]` are condition c's curves, paired by packing.
struct Visibility {
  double shift = 0.0, noise = 0.0, ratio = 0.0;
};
Visibility EffectVisibility(const std::vector<std::vector<Curve>>& with, const std::vector<std::vector<Curve>>& without,
                            std::size_t fitted_replicates, std::size_t grid_points);

// Makes the case folders in `dir` (a case already made is kept: rerunning resumes).
void MakeCases(const HarnessJob& job, const std::string& dir);

// Diagnoses every case folder of `dir` blind and scores it; `on_case` receives each case's result
// (the command writes its gap.json into OUT/<case>/). Throws std::invalid_argument naming the file
// for a case without curves or with a malformed truth.json.
nlohmann::json ScoreCases(const HarnessJob& job, const std::string& dir,
                          const std::function<void(const std::string& name, const GapResult& result)>& on_case);

// The whole harness as `agglofit gap-check` runs it: makes the missing cases in `folder`'s cases/
// (with `given` empty) or reads the case folders of `given`, diagnoses and scores every case, its
// evaluation log in `folder` as <case>/evaluations.jsonl, and `write` puts its other outputs into
// `folder` under "<case>/". Rerunning resumes: a made case is kept, a case whose gap.json is there
// (its diagnosis finished) is scored again from its log on rank 0, and the others resume from their
// logs.
//
// Over K MPI ranks (farm.h) the cases go round the ranks in rounds of K, in case order: each case,
// its making and its diagnosis, on one rank as a one-rank job (farm::Local). A rank other than 0
// works in its own folder (its `folder` is one in its scratch), with its tablets in a cache there,
// and sends the case's files, outputs and new tablets to rank 0, which files them in its folder and
// its cache at the end of the round, as a one-rank run writes them. Cases left over
// (fewer than K: the last round, or fewer cases than ranks) run one after the other with their runs
// spread over the ranks instead. Every rank returns the same score.
using CaseWriter = std::function<void(engine::OutputFolder& folder, const std::string& sub, const GapResult& result)>;
nlohmann::json RunHarness(const HarnessJob& job, engine::OutputFolder& folder, const std::string& given, const CaseWriter& write);

// gap_check.md: the score table and the totals against the targets.
std::string HarnessMarkdown(const nlohmann::json& score);

}  // namespace agglofit::calibration::gap
