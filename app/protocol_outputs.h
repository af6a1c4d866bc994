#pragma once
// The files a protocol run leaves in its output folder: curve.csv, compaction.csv,
// profile_sigma_x.csv, summary.json and the PNG pictures (SI units in the engine; MPa and um here,
// with the unit in each column name).
#include <nlohmann/json.hpp>

#include <string>

#include "agglofit/engine/output_folder.h"
#include "agglofit/protocol/protocol.h"

namespace agglofit::app {

std::string CompactionCsv(const protocol::ProtocolRecord& record);
std::string CurveCsv(const protocol::DiametralResult& d);
std::string ProfileCsv(const protocol::DiametralResult& d);
nlohmann::json Summary(const protocol::ProtocolResult& r);
// sigma1.png (the sigma_1(dL/D) curve with its peak) and compaction.png; returns the reasons of
// pictures that could not be made (empty when all were).
std::string WritePlots(engine::OutputFolder& folder, const protocol::ProtocolResult& r);

}  // namespace agglofit::app
