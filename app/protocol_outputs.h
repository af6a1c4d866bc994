#pragma once
// The files a protocol run leaves in its output folder: curve.csv, compaction.csv,
// profile_sigma_x.csv, summary.json and the PNG pictures (SI units in the engine; MPa and um here,
// with the unit in each column name).
#include <nlohmann/json.hpp>

#include <string>

#include "agglofit/protocol/protocol.h"

namespace agglofit::app {

void WriteCompactionCsv(const std::string& path, const protocol::ProtocolRecord& record);
void WriteCurveCsv(const std::string& path, const protocol::DiametralResult& d);
void WriteProfileCsv(const std::string& path, const protocol::DiametralResult& d);
nlohmann::json Summary(const protocol::ProtocolResult& r);
// sigma1.png (the sigma_1(dL/D) curve with its peak) and compaction.png; returns the reasons of
// pictures that could not be made (empty when all were).
std::string WritePlots(const std::string& dir, const protocol::ProtocolResult& r);
// Writes text to path through a temporary file and a rename, so a reader never sees half a file.
void WriteFileAtomically(const std::string& path, const std::string& text);

}  // namespace agglofit::app
