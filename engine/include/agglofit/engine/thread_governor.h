#pragma once
// The team size of the engine's parallel loops, chosen step by step from measured step times.
//
// Why: every step has a few barriers (the slab phases, the bond pass, the per-particle pass), and a
// barrier waits for its slowest thread. On a machine where another process holds one of the cores,
// the thread that shares that core is descheduled for whole scheduler slices, and each barrier then
// waits for it: a 2-thread run became 8-25x slower than a 1-thread run. The governor times blocks of
// steps (about 10 ms each) at the team it has chosen, and now and then a short block (4 ms) at
// another team size (a probe: halving down to one thread, and back up); a team that wins two probes in a row (5 %
// faster) takes over. A probe that loses doubles the time until the next one (from 8 blocks up to
// 256, i.e. about 2.5 s), so a quiet machine spends well under 1 % of its time probing; a step time
// that doubles or halves (the machine got busy, or quiet again) probes at once.
//
// Results do not depend on it: every parallel loop of the engine gives the same bits on any number
// of threads (neighbour_list.h), so changing the team between steps changes the speed only.
// Off (a fixed team) for benchmarks that compare thread counts: SetAdaptiveThreads(false).
#include <vector>

namespace agglofit::engine {

// Process-wide switch (default on). Benchmarks of a given thread count turn it off.
void SetAdaptiveThreads(bool on);
bool AdaptiveThreads();

struct TeamUse {
  int team = 1;
  long long steps = 0;
  double seconds = 0.0;
};

class ThreadGovernor {
 public:
  // max_team: the most threads to use (the OpenMP limit of the calling thread); adaptive: vary it.
  ThreadGovernor(int max_team, bool adaptive);

  // The team for the next step.
  int team() const { return options_[running_].team; }
  // After a step of the team team(): its wall time [s]. An irregular step (one that rebuilt the
  // neighbour list: several plain steps' work) is counted in Use() but not timed against the others.
  // In a large sample a block is a step or two, and a rebuild inside one read as the machine slowing
  // down, which probes at once: at 120,000 particles a probe on half the team every dozen steps.
  void StepDone(double seconds, bool irregular = false);

  // Steps and their wall time so far at each team size, largest team first (for reports).
  std::vector<TeamUse> Use() const;

 private:
  struct Option {
    int team = 1;
    double seconds_per_step = -1.0;  // moving estimate; < 0 before the first block
    long long steps = 0;
    double seconds = 0.0;
  };
  void EndBlock();

  std::vector<Option> options_;  // max_team, max_team / 2, ..., 1
  bool adaptive_ = true;
  int chosen_ = 0;   // index of the chosen team
  int running_ = 0;  // index of the team of the block running (the chosen one, or a probe)
  double block_seconds_ = 0.0;
  int block_steps_ = 0;
  int probe_interval_ = 0;  // exploiting blocks between probes
  int blocks_to_probe_ = 0;
  int next_probe_ = 0;      // the alternative probed next (they take turns)
  int irregular_run_ = 0;  // irregular steps in a row
  int wins_ = 0, wins_of_ = -1;  // consecutive probes that beat the chosen team, and whose
};

}  // namespace agglofit::engine
