#include "agglofit/engine/thread_governor.h"

#include <algorithm>
#include <atomic>

namespace agglofit::engine {

namespace {

std::atomic<bool> g_adaptive{true};

constexpr double kBlockSeconds = 0.01;  // a block: steps until this much wall time has passed
constexpr double kProbeSeconds = 0.004; // a probe's block, at least kProbeSteps steps
constexpr int kProbeSteps = 2;
constexpr int kFirstInterval = 8;       // blocks between probes after a change
constexpr int kMaxInterval = 256;
constexpr double kSwitchGain = 0.95;    // a probe must be 5 % faster to take over
constexpr double kJump = 2.0;           // a step time this much off its estimate probes at once
constexpr int kWinsToSwitch = 2;        // consecutive winning probes of one team before it takes over
constexpr int kIrregularRule = 8;       // this many irregular steps in a row are timed like the others

}  // namespace

void SetAdaptiveThreads(bool on) { g_adaptive = on; }
bool AdaptiveThreads() { return g_adaptive; }

ThreadGovernor::ThreadGovernor(int max_team, bool adaptive) : adaptive_(adaptive) {
  for (int t = std::max(1, max_team);; t /= 2) {
    options_.push_back({t});
    if (t == 1) break;
  }
  probe_interval_ = blocks_to_probe_ = kFirstInterval;
}

void ThreadGovernor::StepDone(double seconds, bool irregular) {
  ++options_[running_].steps;
  options_[running_].seconds += seconds;
  if (!adaptive_ || options_.size() == 1) return;
  if (!irregular) irregular_run_ = 0;
  else if (++irregular_run_ < kIrregularRule) return;  // timed only when such steps are all there is
  block_seconds_ += seconds;
  ++block_steps_;
  if (running_ == chosen_ ? block_seconds_ >= kBlockSeconds
                          : block_seconds_ >= kProbeSeconds && block_steps_ >= kProbeSteps)
    EndBlock();
}

void ThreadGovernor::EndBlock() {
  const double per_step = block_seconds_ / block_steps_;
  block_seconds_ = 0.0;
  block_steps_ = 0;
  Option& ran = options_[running_];
  const double before = ran.seconds_per_step;
  ran.seconds_per_step = before < 0.0 ? per_step : 0.5 * (before + per_step);
  if (running_ != chosen_) {  // a probe: keep the faster team
    if (per_step < kSwitchGain * options_[chosen_].seconds_per_step) {
      wins_ = wins_of_ == running_ ? wins_ + 1 : 1;
      wins_of_ = running_;
      if (wins_ >= kWinsToSwitch) {
        chosen_ = running_;
        wins_ = 0;
      }
      probe_interval_ = kFirstInterval;
    } else {
      wins_ = 0;
      probe_interval_ = std::min(2 * probe_interval_, kMaxInterval);
    }
    blocks_to_probe_ = probe_interval_;
  } else if (before > 0.0 && (per_step > kJump * before || per_step * kJump < before)) {
    probe_interval_ = kFirstInterval;  // the machine changed: look again now
    blocks_to_probe_ = 0;
  } else {
    --blocks_to_probe_;
  }
  running_ = chosen_;
  if (blocks_to_probe_ <= 0) {
    // The alternatives take turns.
    const int n = static_cast<int>(options_.size());
    next_probe_ = (next_probe_ + 1) % n;
    if (next_probe_ == chosen_) next_probe_ = (next_probe_ + 1) % n;
    running_ = next_probe_;
  }
}

std::vector<TeamUse> ThreadGovernor::Use() const {
  std::vector<TeamUse> out;
  for (const Option& o : options_) out.push_back({o.team, o.steps, o.seconds});
  return out;
}

}  // namespace agglofit::engine
