#include "agglofit/protocol/scenario_file.h"

#include "agglofit/engine/model_config.h"

namespace agglofit::protocol {

namespace {

// A scenario file that says nothing (null, or an object without a key) is a mistake, not a request
// for the defaults: a truncated or wrongly generated file would otherwise run the default scenario
// under its name. Without a file the command runs the defaults.
void CheckScenarioDocument(const nlohmann::json& j, const std::string& file) {
  if (j.is_null())
    throw engine::ConfigError(file + ": $: the file holds null; expected a JSON object of scenario settings "
                              "(give no file for the default scenario)");
  if (j.is_object() && j.empty())
    throw engine::ConfigError(file + ": $: the file holds an empty object; expected scenario settings "
                              "(give no file for the default scenario)");
}

}  // namespace

LoadedScenario LoadScenario(const std::string& file, const std::vector<std::string>& sets,
                            const std::optional<ScenarioFallback>& fallback) {
  nlohmann::json j = nlohmann::json::object();
  std::string where = "$";
  if (!file.empty()) {
    j = engine::ReadJsonFile(file);
    CheckScenarioDocument(j, file);
    where = file + ": $";
  } else if (fallback) {
    j = fallback->scenario;
    where = fallback->where;
  }
  for (const std::string& s : sets) ApplyOverride(j, s);
  Scenario parsed = ParseScenario(j, where);
  return {std::move(j), std::move(parsed)};
}

}  // namespace agglofit::protocol
