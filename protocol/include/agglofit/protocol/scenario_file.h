#pragma once
// The scenario a command runs: a JSON file (or a document the command already holds, e.g. a
// checkpoint's scenario or a table config's "scenario"), then the --set overrides, validated at load
// time so that an error names the file and the JSON path it came from.
#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

#include "agglofit/engine/time_step_guard.h"
#include "agglofit/protocol/scenario.h"

namespace agglofit::protocol {

// A scenario document used when no file is given, and how errors name it ("ckpt (its scenario): $").
struct ScenarioFallback {
  nlohmann::json scenario;
  std::string where;  // the path prefix of its error messages
};

struct LoadedScenario {
  nlohmann::json given;  // the document with the overrides applied, defaults not filled in
  Scenario parsed;       // validated, with every default filled in (parsed.resolved)
};

// Reads `file` (when not empty), else takes the fallback (when given), else the default scenario {};
// applies each "path=value" of `sets` in order and validates. Errors name "<file>: $.path" (or the
// fallback's prefix, or "$").
LoadedScenario LoadScenario(const std::string& file, const std::vector<std::string>& sets,
                            const std::optional<ScenarioFallback>& fallback = std::nullopt);

// Runs `run`; a time step refused while the scenario runs (its message names the JSON path) also
// names the file the scenario came from, when there is one.
template <class Run>
auto NamingScenarioFile(const std::string& file, Run&& run) -> decltype(run()) {
  try {
    return run();
  } catch (const engine::TimeStepError& e) {
    if (file.empty()) throw;
    throw engine::TimeStepError(file + ": " + e.what());
  }
}

}  // namespace agglofit::protocol
