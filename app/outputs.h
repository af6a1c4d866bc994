#pragma once
// The output folder of a command (engine/output_folder.h): locked, published as one unit, marked by
// complete.json with the command and this program's version.
#include <string>
#include <vector>

#include "agglofit/engine/output_folder.h"

namespace agglofit::app {

inline engine::OutputFolder OpenOutputs(const std::string& dir, const std::string& command,
                                        std::vector<std::string> outputs, std::vector<std::string> resumable = {}) {
  return engine::OutputFolder(dir, {command, AGGLOFIT_VERSION, std::move(outputs), std::move(resumable)});
}

}  // namespace agglofit::app
