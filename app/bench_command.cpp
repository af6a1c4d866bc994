// `agglofit bench`: throughput of the engine on a dense polydisperse periodic packing, the same
// benchmark the peers (LAMMPS, LIGGGHTS) run in ../shared/bench/peers.
#include <malloc.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include "agglofit/engine/lanes.h"
#include "agglofit/engine/checkpoint.h"
#include "agglofit/engine/lammps_data.h"
#include "agglofit/engine/model_config.h"
#include "agglofit/engine/observables.h"
#include "agglofit/engine/packing.h"
#include "agglofit/engine/simulation.h"
#include "agglofit/engine/thread_governor.h"
#include "commands.h"
#include "progress_line.h"

namespace agglofit::app {

namespace {

using namespace agglofit::engine;

struct BenchOptions {
  std::size_t particles = 10000;
  std::int64_t steps = 2000;
  int threads = 1;
  std::string law = "linear";
  std::string packing;
  int rebuild_every = 0;
  std::int64_t warmup = 200;
  std::uint64_t seed = 12345;
  bool fixed_threads = false;
  bool bonds = false;      // bond the touching pairs after the warm-up (the bonded stage's step)
  std::string checkpoint;  // write the state here after the timed loop and read it back
};

// Peak resident memory of this process [bytes] (VmHWM).
std::size_t PeakMemoryBytes() {
  std::ifstream in("/proc/self/status");
  std::string key;
  while (in >> key) {
    if (key == "VmHWM:") {
      std::size_t kb = 0;
      in >> kb;
      return kb * 1024;
    }
    std::getline(in, key);
  }
  return 0;
}

// Restarts the peak resident set (VmHWM) from the current one, so that each phase's own peak is
// seen (Linux 4.0 and later; elsewhere the peaks include the earlier phases).
void RestartPeakMemory() {
  malloc_trim(0);  // return the freed pages of the phase before
  std::ofstream("/proc/self/clear_refs") << "5";
}

// The allocated arrays item by item; the peak resident set above them is the program (code,
// libraries, thread stacks) and what a step allocates only for a while (a list build's grid).
void PrintMemoryUse(const std::vector<MemoryItem>& items, std::size_t n) {
  std::printf("allocated arrays after the timed loop: %.1f MB, %.0f B/particle\n", TotalBytes(items) / 1e6,
              static_cast<double>(TotalBytes(items)) / n);
  for (const MemoryItem& m : items) {
    if (m.bytes == 0) continue;
    std::printf("  %-46s %8.1f MB %6.0f B/particle", m.name.c_str(), m.bytes / 1e6, static_cast<double>(m.bytes) / n);
    if (m.per_what > 0 && m.what != "particle")
      std::printf("  (%.1f B per %s, %.2f per particle)", static_cast<double>(m.bytes) / m.per_what, m.what.c_str(),
                  static_cast<double>(m.per_what) / n);
    std::printf("\n");
  }
}

Model BenchModel(const BenchOptions& o) {
  nlohmann::json cfg = {{"contact", {{"law", o.law}}}, {"gravity_m_s2", 0.0}};
  Model m = ParseEngineConfig(cfg).model;
  m.rebuild_every = o.rebuild_every;
  // The linear law at the peers' dt is above the two-body bound of the smallest spheres, as it is
  // in the peers' runs; the static damped state stays quiet. The paper law is well inside its bound.
  m.allow_dt_above_bound = o.law == "linear";
  return m;
}

void RunBench(const BenchOptions& o) {
  omp_set_num_threads(o.threads);
  SetAdaptiveThreads(!o.fixed_threads);
  State state;
  std::string source;
  if (!o.packing.empty()) {
    state = ReadLammpsData(o.packing);
    source = o.packing;
  } else {
    DensePackingSpec spec;
    spec.particles = o.particles;
    spec.seed = o.seed;
    spec.progress = [](const char* stage, int step, double z) {
      StderrProgress().Status(Printf("packing: %-15s step %6d  contacts/particle %.2f", stage, step, z));
    };
    state = BuildDensePacking(spec, Material{});
    StderrProgress().Clear();
    source = "built (RSA 0.30 -> 0.665, seed " + std::to_string(o.seed) + ")";
  }
  const Model model = BenchModel(o);
  auto owned = std::make_unique<Simulation>(model, std::move(state));
  Simulation& sim = *owned;
  const std::size_t packing_peak = PeakMemoryBytes();
  RestartPeakMemory();
  const StepStatus warm = sim.Run(o.warmup);
  if (!warm.ok()) throw std::runtime_error(warm.message);
  std::size_t bonds = 0;
  if (o.bonds) bonds = sim.FormBonds().bonds;
  const std::uint64_t builds0 = sim.state().list_builds;
  const auto t0 = std::chrono::steady_clock::now();
  const StepStatus run = sim.Run(o.steps);
  const auto t1 = std::chrono::steady_clock::now();
  if (!run.ok()) throw std::runtime_error(run.message);
  const double seconds = std::chrono::duration<double>(t1 - t0).count();
  const std::size_t n = sim.state().particles.size();
  const double rate = static_cast<double>(n) * static_cast<double>(o.steps) / seconds;
  const std::size_t peak = PeakMemoryBytes();
  double save_s = 0.0, load_s = 0.0;
  std::size_t checkpoint_peak = 0, checkpoint_bytes = 0;
  const double contacts = ContactsPerParticle(sim.state()), pairs = static_cast<double>(sim.state().pairs.size()) / n;
  const std::uint64_t builds = sim.state().list_builds - builds0;
  const std::vector<TeamUse> use = sim.ThreadUse();
  const std::vector<MemoryItem> memory = sim.MemoryUse();
  if (!o.checkpoint.empty()) {
    RestartPeakMemory();
    const auto c0 = std::chrono::steady_clock::now();
    SaveCheckpoint(o.checkpoint, sim.state());
    const auto c1 = std::chrono::steady_clock::now();
    // Read back as a run that resumes from it does: into a process that holds no other state.
    const std::size_t written_bonds = sim.state().bonds.size();
    owned.reset();
    const LoadedCheckpoint back = LoadCheckpoint(o.checkpoint);
    const auto c2 = std::chrono::steady_clock::now();
    if (back.state.particles.size() != n || back.state.bonds.size() != written_bonds)
      throw std::runtime_error(o.checkpoint + ": the checkpoint read back does not hold the state written");
    save_s = std::chrono::duration<double>(c1 - c0).count();
    load_s = std::chrono::duration<double>(c2 - c1).count();
    checkpoint_peak = PeakMemoryBytes();
    checkpoint_bytes = std::filesystem::file_size(o.checkpoint);
  }
  std::printf("agglofit bench: law %s, %zu particles, %lld steps, %d thread(s), packing %s\n", o.law.c_str(), n,
              static_cast<long long>(o.steps), o.threads, source.c_str());
  std::printf("contact kernel: %d contact(s) per vector (%s)\n", kContactLanes,
              AGGLOFIT_LANES ? "AVX-512" : "one at a time: built without AVX-512");
  std::printf("contacts/particle %.3f, candidate pairs/particle %.3f, list builds in timed loop %llu\n", contacts,
              pairs, static_cast<unsigned long long>(builds));
  std::printf("loop %.3f s, %.3g s per step\n", seconds, seconds / o.steps);
  std::string teams;
  long long all = 0;
  double all_s = 0.0;
  for (const TeamUse& u : use) all += u.steps, all_s += u.seconds;
  for (const TeamUse& u : use) {
    char buf[96];
    std::snprintf(buf, sizeof buf, " %d: %.1f %% of steps, %.1f %% of time;", u.team, 100.0 * u.steps / std::max(1LL, all),
                  100.0 * u.seconds / std::max(1e-300, all_s));
    teams += buf;
  }
  std::printf("steps by team size (%s):%s\n", o.fixed_threads ? "fixed" : "adaptive", teams.c_str());
  if (o.bonds)
    std::printf("bonds/particle %.3f (%zu parallel bonds formed after the warm-up)\n", static_cast<double>(bonds) / n,
                bonds);
  std::printf("peak memory %.1f MB, %.0f B/particle (building the packing: %.1f MB)\n", peak / 1e6,
              static_cast<double>(peak) / n, packing_peak / 1e6);
  PrintMemoryUse(memory, n);
  if (!o.checkpoint.empty())
    std::printf("checkpoint %.1f MB (%.0f B/particle): written in %.2f s, read back in %.2f s, peak memory "
                "meanwhile %.1f MB, %.0f B/particle\n",
                checkpoint_bytes / 1e6, static_cast<double>(checkpoint_bytes) / n, save_s, load_s, checkpoint_peak / 1e6,
                static_cast<double>(checkpoint_peak) / n);
  std::printf("%.4g particle-steps/s\n", rate);
}

}  // namespace

void RegisterBench(CLI::App& app) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* cmd = app.add_subcommand("bench", "time the engine on a dense polydisperse periodic packing");
  cmd->add_option("--particles", o->particles, "number of particles of the built packing")->check(CLI::Range(100, 10000000));
  cmd->add_option("--steps", o->steps, "timed steps")->check(CLI::Range(1, 100000000));
  cmd->add_option("--threads", o->threads, "OpenMP threads")->check(CLI::Range(1, 1024));
  cmd->add_option("--law", o->law, "contact law: linear (the peers' law) or paper")
      ->check(CLI::IsMember({"linear", "paper"}));
  cmd->add_option("--packing", o->packing, "LAMMPS data file (atom_style sphere, periodic box) to time instead")
      ->check(CLI::ExistingFile);
  cmd->add_option("--rebuild-every", o->rebuild_every, "force a neighbour rebuild every n steps (0: skin criterion)")
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--warmup", o->warmup, "untimed steps before the timed loop")->check(CLI::Range(0, 100000000));
  cmd->add_option("--seed", o->seed, "seed of the built packing");
  cmd->add_flag("--fixed-threads", o->fixed_threads,
                "always use --threads threads (default: the engine drops to fewer when that runs faster, "
                "e.g. on a busy machine)");
  cmd->add_flag("--bonds", o->bonds,
                "form parallel bonds between the touching pairs after the warm-up, so that the timed loop runs "
                "the bonded stage's step");
  cmd->add_option("--checkpoint", o->checkpoint,
                  "after the timed loop, write the state to this checkpoint file and read it back (timed, with "
                  "its peak memory)");
  cmd->callback([o] { RunBench(*o); });
}

}  // namespace agglofit::app
