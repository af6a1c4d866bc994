#include "agglofit/protocol/bonded_stage.h"

#include "agglofit/protocol/stage_settings.h"

namespace agglofit::protocol {

ProtocolResult RunBondedStage(ProtocolCheckpoint tablet, const nlohmann::json& run, const ProtocolOptions& options) {
  const int diametral = static_cast<int>(Stage::kDiametral);
  if (tablet.record.completed != diametral)
    throw ProtocolError("the bonded stage runs on a relaxed tablet (" + std::to_string(diametral) +
                        " stages done); this checkpoint has " + std::to_string(tablet.record.completed));
  const Scenario scenario = ParseScenario(BondedScenario(tablet.scenario, run));
  return RunProtocol(scenario, options, std::move(tablet));
}

}  // namespace agglofit::protocol
