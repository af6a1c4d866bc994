// `agglofit simulate [CONFIG] --out DIR [--from CHECKPOINT] [--set path=value]...`: the paper's
// five-stage tablet protocol (filling, compaction, unloading, relaxation, diametral compression) with
// a checkpoint after every stage, the measured curves, a summary and pictures.
#include <omp.h>

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "agglofit/protocol/bonded_stage.h"
#include "agglofit/protocol/protocol.h"
#include "agglofit/protocol/scenario_file.h"
#include "agglofit/engine/vtk_writer.h"
#include "commands.h"
#include "outputs.h"
#include "progress_line.h"
#include "protocol_outputs.h"

namespace agglofit::app {

namespace {

using namespace agglofit::engine;
using namespace agglofit::protocol;

struct SimulateOptions {
  std::string config;  // empty: the default scenario (or, with --from, the checkpoint's)
  std::string out = "out/simulate";
  std::string from;
  std::vector<std::string> sets;
  bool vtk = true;
  bool quiet = false;
};

// The progress line of a stage (app/progress_line.h: redrawn in place on a terminal, plain lines in a log).
ProtocolOptions::Progress MakeProgress() {
  return [](const ProgressInfo& p) {
    std::string eta;
    if (p.eta_seconds >= 0.0) eta = "  ETA " + std::to_string(static_cast<long long>(p.eta_seconds)) + " s";
    StderrProgress().Status(Printf("%-11s step %9lld  %s  %.0f steps/s%s", p.stage, static_cast<long long>(p.stage_steps),
                                   p.quantity.c_str(), p.steps_per_second, eta.c_str()));
  };
}

// Records the two VTK files of a snapshot that were written (the bonds only once bonds exist).
// ", 2 threads on 96 % of the steps": how much of a stage ran on its largest team, when that is
// more than one thread (the engine takes fewer while that is faster).
std::string ThreadsNote(const StageRecord& s) {
  if (s.steps_on_threads.empty() || s.steps_on_threads.rbegin()->first < 2 || s.steps <= 0) return "";
  const auto& [team, steps] = *s.steps_on_threads.rbegin();
  return Printf(", %d threads on %.0f %% of the steps", team, 100.0 * static_cast<double>(steps) / static_cast<double>(s.steps));
}

void RecordVtk(engine::OutputFolder& folder, const std::string& stem) {
  for (const char* part : {"_particles.vtp", "_bonds.vtp"})
    if (std::filesystem::exists(folder.Path(stem + part))) folder.Record(stem + part);
}

// The config file, else the checkpoint's own scenario, else the default one; then the overrides.
Scenario ResolveScenario(const SimulateOptions& o, const ProtocolCheckpoint* from) {
  std::optional<ScenarioFallback> fallback;
  if (from) fallback = ScenarioFallback{from->scenario, o.from + " (its scenario): $"};
  return LoadScenario(o.config, o.sets, fallback).parsed;
}

void RunSimulate(const SimulateOptions& o) {
  namespace fs = std::filesystem;
  // The checkpoints are resumable (--from may name one of this folder's own).
  engine::OutputFolder folder = OpenOutputs(
      o.out, "simulate",
      {"scenario.json", "compaction.csv", "curve.csv", "profile_sigma_x.csv", "summary.json", "sigma1.gp", "sigma1.png",
       "compaction.gp", "compaction.png", "vtk/"},
      {"checkpoints/"});
  std::optional<ProtocolCheckpoint> from;
  if (!o.from.empty()) from = ReadProtocolCheckpoint(o.from);
  const Scenario sc = ResolveScenario(o, from ? &*from : nullptr);
  folder.Write("scenario.json", sc.resolved.dump(2) + "\n");

  ProgressLine& progress = StderrProgress();
  ProtocolOptions opt;
  opt.checkpoint_dir = folder.Path("checkpoints");
  opt.peak_snapshot = o.vtk;
  opt.progress_seconds = progress.terminal() ? 0.5 : 10.0;
  if (!o.quiet) opt.progress = MakeProgress();
  opt.on_stage_end = [&](Stage s, const Simulation& sim, const ProtocolRecord& rec) {
    const StageRecord& done = rec.stages.back();
    if (!o.quiet)
      progress.Line(Printf("%-11s done: %lld steps in %.1f s%s; %s", done.name.c_str(), static_cast<long long>(done.steps),
                           done.wall_seconds, ThreadsNote(done).c_str(), done.stop.c_str()));
    if (o.vtk) {
      const std::string stem = "vtk/" + std::to_string(static_cast<int>(s) + 1) + "_" + StageName(s);
      WriteVtkSnapshot(folder.Path(stem), sim.state());
      RecordVtk(folder, stem);
    }
    if (s == Stage::kCompaction || s == Stage::kUnloading) folder.Write("compaction.csv", CompactionCsv(rec));
  };
  if (!o.quiet)
    progress.Line(Printf("agglofit simulate: %zu particles, die diameter %.3f mm, sigma_z %.0f MPa, E_b %.0f MPa, "
                         "sigma_c %.1f MPa, %d threads%s", sc.sample.particles, sc.sample.die_diameter * 1e3,
                         sc.compaction.sigma_z / 1e6, sc.engine.model.bond.E_b / 1e6, sc.engine.model.bond.sigma_c / 1e6,
                         omp_get_max_threads(), from ? (", from " + o.from).c_str() : ""));
  ProtocolResult r;
  try {
    // From a relaxed tablet, the bonded stage alone (the same runner as fit, synth and table).
    if (from && from->record.completed == static_cast<int>(Stage::kDiametral)) {
      CheckResumable(from->scenario, from->record.completed, sc.resolved);
      r = NamingScenarioFile(o.config.empty() ? o.from + " (its scenario)" : o.config,
                             [&] { return RunBondedStage(std::move(*from), sc.resolved, opt); });
    } else {
      r = NamingScenarioFile(o.config.empty() && from ? o.from + " (its scenario)" : o.config,
                             [&] { return RunProtocol(sc, opt, std::move(from)); });
    }
  } catch (const ProtocolError& e) {
    std::string kept;
    for (int k = 0; k < kStageCount; ++k)
      if (fs::exists(CheckpointPath(opt.checkpoint_dir, static_cast<Stage>(k))))
        kept += "\n  " + CheckpointPath(opt.checkpoint_dir, static_cast<Stage>(k));
    throw std::runtime_error(std::string(e.what()) + (kept.empty() ? "" : "\ncheckpoints kept:" + kept));
  }
  folder.Write("compaction.csv", CompactionCsv(r.record));
  folder.Write("curve.csv", CurveCsv(r.diametral));
  folder.Write("profile_sigma_x.csv", ProfileCsv(r.diametral));
  if (o.vtk) {
    WriteVtkSnapshot(folder.Path("vtk/peak"), r.diametral.peak);
    RecordVtk(folder, "vtk/peak");
  }
  const nlohmann::json summary = Summary(r);
  folder.Write("summary.json", summary.dump(2) + "\n");
  const std::string plot_problems = WritePlots(folder, r);
  for (int k = 0; k < kStageCount; ++k) {
    const std::string name = fs::path(CheckpointPath("checkpoints", static_cast<Stage>(k))).string();
    if (fs::exists(folder.Path(name))) folder.Record(name);
  }
  folder.Complete();
  std::printf("sigma_f = %.4f MPa at dL/D = %.4f (%s)\n", summary["sigma_f_MPa"].get<double>(),
              summary["dLD_at_peak"].get<double>(), r.diametral.stop.c_str());
  std::printf("in-die porosity %.3f at %.1f MPa; CN relaxed %.2f; BCN %.2f; rb %.2f um; tablet D %.3f mm, t %.3f mm\n",
              r.record.porosity_in_die, r.record.sigma_z_reached / 1e6, r.record.coordination_relaxed,
              r.diametral.bond_coordination_initial, r.diametral.formation.radius * 1e6, 2e3 * r.record.tablet_radius,
              1e3 * r.record.tablet_thickness);
  std::printf("bonds %zu, broken %zu (tension %zu, shear %zu); %lld steps in %.1f s\n", r.diametral.formation.bonds,
              r.diametral.bonds_broken, r.diametral.tension_breaks, r.diametral.shear_breaks,
              static_cast<long long>(summary["steps_total"].get<std::int64_t>()),
              summary["wall_seconds_total"].get<double>());
  std::printf("outputs in %s: curve.csv, compaction.csv, profile_sigma_x.csv, summary.json, sigma1.png, "
              "compaction.png, vtk/ (ParaView), checkpoints/, complete.json\n", o.out.c_str());
  if (!plot_problems.empty()) progress.Line("agglofit simulate: warning: no PNG: " + plot_problems);
}

}  // namespace

void RegisterSimulate(CLI::App& app) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "simulate", "the five-stage tablet protocol: fill, compact, unload, relax, diametral compression");
  cmd->add_option("config", o->config, "scenario JSON (protocol/scenario.h); default: plain potato starch at 153 MPa, "
                  "E_b = 220 MPa, sigma_c = tau_c = 12 MPa")->check(CLI::ExistingFile);
  // The last --out wins: scripts/simulate.sh passes a default that its arguments may override.
  cmd->add_option("--out", o->out, "output folder")
      ->capture_default_str()
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  cmd->add_option("--from", o->from, "start after the stage of this checkpoint (e.g. DIR/checkpoints/4_relaxation.ckpt)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", o->sets, "override a setting, e.g. --set engine.bond.E_b_Pa=400e6 (repeatable)");
  AddThreadsOption(cmd);
  cmd->add_flag("!--no-vtk", o->vtk, "do not write VTK snapshots");
  cmd->add_flag("--quiet", o->quiet, "no progress line");
  cmd->callback([o] { RunSimulate(*o); });
}

}  // namespace agglofit::app
