#include "agglofit/protocol/stage_settings.h"

#include <utility>
#include <vector>

#include "agglofit/protocol/effects/effect.h"

namespace agglofit::protocol {

namespace {

// (prefix, first stage reading it); the longest matching prefix wins.
const std::vector<std::pair<std::string, Stage>>& Table() {
  static const std::vector<std::pair<std::string, Stage>> table = {
      {"/engine", Stage::kFilling},            // material, contact law, time step: every stage
      {"/engine/bond", Stage::kDiametral},     // the bonds form at the start of the diametral stage
      {"/sample", Stage::kFilling},
      {"/compaction", Stage::kCompaction},
      {"/unloading", Stage::kUnloading},
      {"/relaxation", Stage::kRelaxation},
      {"/diametral", Stage::kDiametral},
  };
  return table;
}

// A key as a JSON pointer token (RFC 6901).
std::string Escape(const std::string& key) {
  std::string out;
  for (char c : key) out += c == '~' ? "~0" : c == '/' ? "~1" : std::string(1, c);
  return out;
}

bool Under(const std::string& pointer, const std::string& prefix) {
  return pointer == prefix || pointer.rfind(prefix + "/", 0) == 0;
}

// Removes from `j` (the object at `pointer`) every member first read by the diametral stage.
void EraseBonded(nlohmann::json& j, const std::string& pointer) {
  if (!j.is_object()) return;
  for (auto it = j.begin(); it != j.end();) {
    const std::string child = pointer + "/" + Escape(it.key());
    if (FirstStageReading(child) == Stage::kDiametral) {
      it = j.erase(it);
    } else {
      EraseBonded(it.value(), child);
      ++it;
    }
  }
}

// Copies from `from` into `to` every member first read by the diametral stage (creating the objects
// on the way only where something is copied).
void CopyBonded(const nlohmann::json& from, nlohmann::json& to, const std::string& pointer) {
  if (!from.is_object()) return;
  for (auto it = from.begin(); it != from.end(); ++it) {
    const std::string child = pointer + "/" + Escape(it.key());
    if (FirstStageReading(child) == Stage::kDiametral) {
      to[it.key()] = it.value();
    } else if (it.value().is_object()) {
      nlohmann::json sub = to.contains(it.key()) && to[it.key()].is_object() ? to[it.key()] : nlohmann::json::object();
      const nlohmann::json before = sub;
      CopyBonded(it.value(), sub, child);
      if (sub != before) to[it.key()] = std::move(sub);
    }
  }
}

}  // namespace

Stage FirstStageReading(const std::string& pointer) {
  if (Under(pointer, "/effects") && pointer.size() > 9) {
    std::string name = pointer.substr(9);
    name = name.substr(0, name.find('/'));
    const EffectSpec* e = FindEffect(name);
    if (e && !e->stages.Empty()) return static_cast<Stage>(e->stages.First());
    return Stage::kFilling;
  }
  std::size_t best = 0;
  Stage stage = Stage::kFilling;
  for (const auto& [prefix, s] : Table())
    if (Under(pointer, prefix) && prefix.size() > best) best = prefix.size(), stage = s;
  return stage;
}

nlohmann::json WithoutBondedStageSettings(const nlohmann::json& scenario) {
  nlohmann::json j = scenario;
  EraseBonded(j, "");
  if (j.contains("effects") && j["effects"].is_object() && j["effects"].empty()) j.erase("effects");
  return j;
}

nlohmann::json BondedScenario(const nlohmann::json& tablet, const nlohmann::json& run) {
  nlohmann::json j = WithoutBondedStageSettings(tablet);
  CopyBonded(run, j, "");
  return j;
}

}  // namespace agglofit::protocol
