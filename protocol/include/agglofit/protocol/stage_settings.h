#pragma once
// Which settings of a scenario each stage reads: one table, from which follow
//   - what a resumed run may change (CheckResumable: nothing a completed stage has read),
//   - the key of a cached tablet (what stages 1-4 read), and
//   - the overlay of a bonded-stage run on a cached tablet (BondedScenario: stages 1-4 as the tablet
//     was made, everything the bonded stage reads from the run's own scenario).
// A setting is named by its JSON pointer ("/engine/bond/E_b_Pa"); the longest listed prefix decides,
// and a setting the table does not list counts as read from the first stage on (the safe side).
// An effect's settings (/effects/<name>) are first read in the first stage it declares.
#include <nlohmann/json.hpp>

#include <string>

#include "agglofit/protocol/stage.h"

namespace agglofit::protocol {

// The first stage that reads the setting at `pointer`.
Stage FirstStageReading(const std::string& pointer);

// `scenario` without the settings that only the bonded (diametral) stage reads.
nlohmann::json WithoutBondedStageSettings(const nlohmann::json& scenario);

// The scenario of a bonded-stage run on a tablet: the tablet's settings of stages 1-4, and every
// setting the bonded stage reads taken from `run` (given or absent: absent means its default).
nlohmann::json BondedScenario(const nlohmann::json& tablet, const nlohmann::json& run);

}  // namespace agglofit::protocol
