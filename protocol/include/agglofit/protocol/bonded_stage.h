#pragma once
// The one way to run the bonded stage (bond formation and diametral compression) on a prepared
// tablet: fit evaluations, synthetic twins, the paper table, characterise and `simulate --from` all
// come here. The tablet keeps the settings it was made with for stages 1-4; everything the bonded
// stage reads (engine.bond, diametral, the effects acting there) comes from the run's scenario, given
// or default (stage_settings.h).
#include <nlohmann/json.hpp>

#include "agglofit/protocol/protocol.h"

namespace agglofit::protocol {

// `tablet` must be a relaxation checkpoint (stages 1-4 done); throws ProtocolError otherwise.
ProtocolResult RunBondedStage(ProtocolCheckpoint tablet, const nlohmann::json& run, const ProtocolOptions& options = {});

}  // namespace agglofit::protocol
