#pragma once
// The stages of the protocol (protocol.h): small objects over the same Simulation::Step(), each with
// its own stop condition, sharing a StageContext that holds the simulation and the record.
#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "agglofit/engine/time_step_guard.h"
#include "agglofit/protocol/protocol.h"

namespace agglofit::protocol::detail {

struct StageContext {
  StageContext(const Scenario& s, const ProtocolOptions& o) : scenario(s), options(o) {}
  const Scenario& scenario;
  const ProtocolOptions& options;
  std::optional<Simulation> sim;
  ProtocolRecord record;
  DiametralResult diametral;
  std::shared_ptr<SeatedStates> seated;  // the checkpoint's (protocol.h)

  // Advances one step; a failed step ends the stage with a ProtocolError naming it.
  void Step(const char* stage);
  // Calls options.progress about every progress_seconds; `describe` fills quantity and fraction.
  template <class Describe>
  void Progress(const char* stage, Describe&& describe) {
    if (!options.progress || (stage_steps & 31) != 0) return;
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_report).count() < options.progress_seconds) return;
    last_report = now;
    ProgressInfo info{stage, stage_steps, "", -1.0, 0.0};
    describe(info);
    const double secs = std::chrono::duration<double>(now - stage_start).count();
    info.steps_per_second = secs > 0.0 ? static_cast<double>(stage_steps) / secs : 0.0;
    if (info.fraction > 0.0 && info.steps_per_second > 0.0) {
      const double counted = static_cast<double>(stage_steps - info.fraction_from_step) / info.steps_per_second;
      info.eta_seconds = counted * (1.0 - info.fraction) / info.fraction;
    }
    options.progress(info);
  }
  void BeginStage();
  Simulation& Sim() { return *sim; }

  std::int64_t stage_steps = 0;
  std::chrono::steady_clock::time_point stage_start, last_report;
};

class StageRunner {
 public:
  virtual ~StageRunner() = default;
  virtual Stage id() const = 0;
  // Runs the stage to its stop condition; returns why it stopped (a sentence for the summary).
  virtual std::string Run(StageContext& c) = 0;
};

// Runs `configure` (which builds the simulation or sets its model); a time step above the stability
// bound is reported with the scenario setting that chose it (the engine knows no scenario).
template <class Configure>
void NamingTimeStep(const std::string& setting, Configure&& configure) {
  try {
    configure();
  } catch (const engine::TimeStepError& e) {
    throw engine::TimeStepError(setting + ": " + e.what());
  }
}
inline constexpr const char* kTimeStepSetting = "$.engine.time_step_s";
inline constexpr const char* kBondedTimeStepSetting = "$.engine.time_step_s x $.diametral.time_step_factor";

std::unique_ptr<StageRunner> MakeFilling();
std::unique_ptr<StageRunner> MakeCompaction();
std::unique_ptr<StageRunner> MakeUnloading();
std::unique_ptr<StageRunner> MakeRelaxation();
std::unique_ptr<StageRunner> MakeDiametral();

// The axial stress on the piston and the in-die porosity of the current state.
double PistonStress(const StageContext& c);
double InDiePorosity(const StageContext& c);

}  // namespace agglofit::protocol::detail
