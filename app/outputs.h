#pragma once
// The output folder of a command (engine/output_folder.h): locked, published as one unit, marked by
// complete.json with the command and this program's version.
#include <string>
#include <vector>

#include "agglofit/calibration/farm.h"
#include "agglofit/engine/output_folder.h"
#include "version.h"

namespace agglofit::app {

// Over several MPI ranks (calibration/farm.h) rank 0 writes the outputs; another rank's folder is one
// in its scratch folder, which it writes alike and which goes with the scratch at the end.
inline engine::OutputFolder OpenOutputs(const std::string& dir, const std::string& command,
                                        std::vector<std::string> outputs, std::vector<std::string> resumable = {}) {
  static int opened = 0;
  const std::string at =
      calibration::farm::IsRoot() ? dir : calibration::farm::ScratchDir() + "/outputs_" + std::to_string(opened++);
  return engine::OutputFolder(at, {command, kVersion, std::move(outputs), std::move(resumable)});
}

}  // namespace agglofit::app
