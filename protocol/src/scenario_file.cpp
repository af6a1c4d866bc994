#include "agglofit/protocol/scenario_file.h"

#include "agglofit/engine/model_config.h"

namespace agglofit::protocol {

LoadedScenario LoadScenario(const std::string& file, const std::vector<std::string>& sets,
                            const std::optional<ScenarioFallback>& fallback) {
  nlohmann::json j = nlohmann::json::object();
  std::string where = "$";
  if (!file.empty()) {
    j = engine::ReadJsonFile(file);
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
