// `agglofit gap`: where the fitted base model misses the curves, which effect of the library causes
// it, and how far the gap shrinks with it (calibration/gap/diagnosis.h); gap.json, gap.md and plots.
// `agglofit gap-check`: the withheld-effect harness (calibration/gap/harness.h).
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "agglofit/calibration/farm.h"
#include "agglofit/calibration/gap/diagnosis.h"
#include "agglofit/calibration/gap/harness.h"
#include "agglofit/protocol/scenario_file.h"
#include "commands.h"
#include "fit_report.h"
#include "gap_report.h"
#include "outputs.h"
#include "progress_line.h"

namespace agglofit::app {

namespace {

using namespace agglofit::calibration::gap;

struct GapOptions {
  std::string config, out = "out/gap", conditions;
  std::vector<std::string> curves, sets;
  GapJob job;
};

void RunGapCommand(GapOptions o) {
  std::vector<std::string> names = GapOutputs();
  names.push_back(kEvaluationLog);
  engine::OutputFolder folder = OpenOutputs(o.out, "gap", names, {kEvaluationLog});
  GapJob job = o.job;
  job.scenario = protocol::LoadScenario(o.config, o.sets).given;
  if (!o.conditions.empty()) {
    const ConditionsFile f = ReadConditions(o.conditions, o.curves);
    job.conditions = f.conditions;
    if (job.held_out.empty()) job.held_out = f.held_out;
  } else {
    job.conditions = {Condition{"all", nlohmann::json::object(), o.curves}};
  }
  job.log_path = folder.Path(kEvaluationLog);
  job.progress = [](const std::string& line) { StderrProgress().Line("gap: " + line); };
  const GapResult r = RunGap(job);
  folder.Record(kEvaluationLog);
  WriteGapOutputs(folder, "", r);
  folder.Complete();
  const nlohmann::json& v = r.json.at("verdict");
  std::printf("verdict: %s", v.at("effect").get<std::string>().c_str());
  if (v.at("effect") != "none")
    std::printf(" (weighted RMS gap %.0f %% smaller on the fitted data, %s on the held-out data)",
                100.0 * v.at("shrink_fitted").get<double>(),
                v.at("shrink_held_out").is_number()
                    ? (std::to_string(static_cast<int>(std::lround(100.0 * v.at("shrink_held_out").get<double>()))) + " %").c_str()
                    : "-");
  std::printf("\noutputs in %s: report.html, gap.json, gap.md, gap_curves.png, gap_regions.png, gap_ranking.png, "
              "evaluations.jsonl, complete.json\n",
              o.out.c_str());
}

void AddGapJobOptions(CLI::App* cmd, GapJob& job) {
  cmd->add_option("--effects", job.candidates, "candidate effects (default: the whole library)")->delimiter(',');
  cmd->add_option("--held-out", job.held_out, "the condition not fitted (default: the last of several)");
  cmd->add_option("--tablet-seeds", job.tablet_seeds, "packing seeds of every condition's tablets (default: 1..fitted replicates)")
      ->delimiter(',');
  cmd->add_option("--grid-points", job.grid_points, "dL/D grid points of each condition")->check(CLI::Range(8, 400))->capture_default_str();
  cmd->add_option("--base-evaluations", job.base_evaluations, "Ceres budget of the base fit")->check(CLI::Range(3, 1000))->capture_default_str();
  cmd->add_option("--refit-candidates", job.refit_candidates, "effects refitted after the screening")->check(CLI::Range(0, 20))->capture_default_str();
  cmd->add_option("--refit-evaluations", job.refit_evaluations, "Ceres budget of each refit")->check(CLI::Range(3, 1000))->capture_default_str();
  cmd->add_option("--screen-z", job.screen_z, "refit only the candidates whose screening lies this many noise sd out")
      ->capture_default_str();
  cmd->add_option("--min-shrink", job.min_shrink, "share of the weighted RMS misfit a verdict's effect must remove")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--cache", job.cache, "folder of prepared tablets")->capture_default_str();
  AddThreadsOption(cmd);
}

struct GapCheckOptions {
  std::string config, out = "out/gap_check", cases, conditions;
  std::vector<std::string> sets;
  HarnessJob harness;
};

void RunGapCheckCommand(GapCheckOptions o) {
  // The made cases and each case's evaluation log are resumable (calibration/gap/harness.h).
  engine::OutputFolder folder = OpenOutputs(o.out, "gap-check", {"gap_check.json", "gap_check.md"},
                                            {"cases/", kEvaluationLog});
  HarnessJob h = o.harness;
  // Without a scenario file the harness's small tablets, with the --set overrides on top.
  h.diagnosis.scenario =
      protocol::LoadScenario(o.config, o.sets, protocol::ScenarioFallback{HarnessScenario(), "the harness scenario"}).given;
  h.progress = [](const std::string& line) { StderrProgress().Line("gap-check: " + line); };
  if (!o.conditions.empty()) {
    if (!o.cases.empty())
      throw std::invalid_argument("gap-check: --conditions sets the made cases' conditions; the case folders of --cases carry "
                                  "their own conditions.json");
    const ConditionsFile f = ReadConditionSettings(o.conditions);
    // A setting the scenario does not know fails here, naming the file, not after the first case's work.
    for (std::size_t i = 0; i < f.conditions.size(); ++i) {
      try {
        protocol::ParseScenario(ConditionScenario(h.diagnosis.scenario, f.conditions[i]));
      } catch (const std::exception& e) {
        throw std::invalid_argument(o.conditions + ": /conditions/" + std::to_string(i) + "/set: " + e.what());
      }
    }
    h.conditions = f.conditions;
    h.held_out = f.held_out;
  }
  // Over several ranks the cases go round them; a rank other than 0 works in its scratch (its folder
  // is one there: OpenOutputs), and rank 0 files what it sends (calibration/gap/harness.h).
  const nlohmann::json score =
      RunHarness(h, folder, o.cases, [](engine::OutputFolder& f, const std::string& sub, const GapResult& r) { WriteGapOutputs(f, sub, r); });
  folder.Write("gap_check.json", score.dump(2) + "\n");
  const std::string md = HarnessMarkdown(score);
  folder.Write("gap_check.md", md);
  folder.Complete();
  std::printf("%s\noutputs in %s: gap_check.json, gap_check.md, <case>/gap.json\n", md.c_str(), o.out.c_str());
}

}  // namespace

void RegisterGap(CLI::App& app) {
  auto o = std::make_shared<GapOptions>();
  CLI::App* cmd = app.add_subcommand("gap", "where the fitted model misses the curves, which effect causes it, how far it shrinks");
  cmd->add_option("config", o->config, "scenario JSON (default: the default scenario)")->check(CLI::ExistingFile);
  cmd->add_option("--curves", o->curves, "curve CSV files (dLD,sigma1_MPa)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--conditions", o->conditions, "conditions.json: which curves belong to which test condition")
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "output folder")->capture_default_str();
  cmd->add_option("--set", o->sets, "scenario override path=value (repeatable)");
  AddGapJobOptions(cmd, o->job);
  cmd->callback([o] { RunGapCommand(*o); });
}

void RegisterGapCheck(CLI::App& app) {
  auto o = std::make_shared<GapCheckOptions>();
  CLI::App* cmd = app.add_subcommand("gap-check", "the gap diagnosis scored on data made with a withheld effect");
  cmd->add_option("config", o->config, "the scenario to diagnose with (default: the harness's small tablets)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--cases", o->cases, "read the cases from this folder instead of making them (data/README.md)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", o->out, "output folder")->capture_default_str();
  cmd->add_option("--set", o->sets, "scenario override path=value (repeatable)");
  cmd->add_option("--case-effects", o->harness.effects, "effects the made cases withhold")->delimiter(',');
  cmd->add_option("--strengths", o->harness.strengths, "hidden strengths per effect")->check(CLI::Range(1, 10))->capture_default_str();
  cmd->add_option("--null-cases", o->harness.null_cases, "effect-free cases")->check(CLI::Range(0, 20))->capture_default_str();
  cmd->add_option("--conditions", o->conditions,
                  "the made cases' test conditions: conditions.json without curves (held_out: the one not fitted)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--replicates", o->harness.replicates, "lab replicates per case (per condition with --conditions)")->check(CLI::Range(2, 50))->capture_default_str();
  cmd->add_option("--seed", o->harness.seed, "seed of the hidden strengths")->capture_default_str();
  AddGapJobOptions(cmd, o->harness.diagnosis);
  cmd->callback([o] { RunGapCheckCommand(*o); });
}

}  // namespace agglofit::app
