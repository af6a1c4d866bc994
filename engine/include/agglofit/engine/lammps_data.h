#pragma once
// Reader of LAMMPS data files (write_data) with atom_style sphere: "Atoms" lines
// `id type diameter density x y z [ix iy iz]`, optional "Velocities" lines `id vx vy vz wx wy wz`,
// box from the "xlo xhi" lines. All three axes are taken as periodic (the peers' benchmark box).
#include <stdexcept>
#include <string>

#include "agglofit/engine/state.h"

namespace agglofit::engine {

class DataFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws DataFileError naming the file, the line and what was expected.
State ReadLammpsData(const std::string& path);

}  // namespace agglofit::engine
