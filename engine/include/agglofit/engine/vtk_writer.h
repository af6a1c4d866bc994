#pragma once
// VTK XML PolyData snapshots that ParaView opens: particles as vertices with radius, velocity, force
// and id; bonds as lines between particle centres with an intact flag (0 marks broken bonds, the crack
// pattern). Written as ASCII for portability; two files per snapshot.
#include <string>

#include "agglofit/engine/state.h"

namespace agglofit::engine {

// Writes <stem>_particles.vtp and, when the state has bonds, <stem>_bonds.vtp.
void WriteVtkSnapshot(const std::string& stem, const State& state);

}  // namespace agglofit::engine
