// The thread governor on synthetic step times: it keeps the faster team, takes the other one when the
// machine makes that faster, and a neighbour-list rebuild (a step of several steps' work) is not
// read as the machine slowing down.
#include "agglofit/engine/thread_governor.h"

#include <gtest/gtest.h>

namespace agglofit::testing {
namespace {

using engine::ThreadGovernor;

// A step of `team` threads [s]: plain steps take `one` on one thread and `two` on two; every
// `rebuild_every`-th step rebuilds the list and costs `rebuild_cost` plain steps.
struct Machine {
  double one, two;
  int rebuild_every = 12;
  double rebuild_cost = 4.0;
};

// The share of `steps` steps that ran on one thread, with the rebuild steps reported as irregular
// (as Simulation::Step does) or as plain steps.
double ShareOnOneThread(const Machine& m, int steps, bool report_rebuilds) {
  ThreadGovernor governor(2, true);
  long long on_one = 0;
  for (int k = 0; k < steps; ++k) {
    const int team = governor.team();
    const bool rebuild = k % m.rebuild_every == 0;
    const double plain = team == 1 ? m.one : m.two;
    on_one += team == 1;
    governor.StepDone(rebuild ? m.rebuild_cost * plain : plain, report_rebuilds && rebuild);
  }
  return static_cast<double>(on_one) / steps;
}

// A large sample on a quiet machine: a step of 6 ms on two threads, 9.6 ms on one, so a block (10 ms)
// is two steps and a rebuild step alone is a block that takes four times the estimate.
TEST(ThreadGovernor, RebuildStepsDoNotSetOffProbesOnAQuietMachine) {
  const Machine quiet{9.6e-3, 6e-3};
  // Probes that lose space out from 8 to 256 blocks: 2 steps on one thread per 512 steps at most.
  EXPECT_LT(ShareOnOneThread(quiet, 20000, true), 0.01);
  // Timed as plain steps, each rebuild looks like a machine twice as slow and probes at once: two of
  // every twelve steps on one thread.
  EXPECT_GT(ShareOnOneThread(quiet, 20000, false), 0.10);
}

TEST(ThreadGovernor, TakesOneThreadWhenABusyMachineMakesTwoSlower) {
  const Machine busy{9.6e-3, 20e-3};  // the second thread shares its core with another process
  EXPECT_GT(ShareOnOneThread(busy, 20000, true), 0.95);
}

// Irregular steps that are all there is (a rebuild every step) are still timed: the team still adapts.
TEST(ThreadGovernor, AdaptsWhenEveryStepIsIrregular) {
  Machine busy{9.6e-3, 20e-3};
  busy.rebuild_every = 1;
  EXPECT_GT(ShareOnOneThread(busy, 20000, true), 0.95);
}

}  // namespace
}  // namespace agglofit::testing
