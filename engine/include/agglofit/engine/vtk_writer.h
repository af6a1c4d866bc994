#pragma once
// VTK XML PolyData snapshots that ParaView opens: particles as vertices with radius, velocity, force
// and id; bonds as lines between particle centres with an intact flag (0 marks broken bonds, the crack
// pattern). Written as ASCII for portability; two files per snapshot.
#include <cstdint>
#include <string>
#include <vector>

#include "agglofit/engine/state.h"

namespace agglofit::engine {

// What a snapshot shows of a state, copied out of it: about 90 bytes per particle and 17 per bond,
// where the state itself holds contact histories and bond forces (a copy of it doubled the bonded
// stage's memory). The walls keep their name and last force.
struct Snapshot {
  std::vector<Vec3> position, velocity, force;
  std::vector<double> radius;
  std::vector<std::int64_t> id;
  bool bonds_formed = false;
  std::vector<std::uint32_t> bond_first, bond_second;
  std::vector<std::uint8_t> bond_intact;
  std::vector<double> bond_radius;
  struct WallLoad {
    std::string name;
    Vec3 force;  // of the particles on the wall [N]
  };
  std::vector<WallLoad> walls;
};

// Fills `into` from the state, reusing its storage (taken again and again at a running peak).
void TakeSnapshot(const State& state, Snapshot& into);

// Writes <stem>_particles.vtp and, when the snapshot has bonds, <stem>_bonds.vtp.
void WriteVtkSnapshot(const std::string& stem, const Snapshot& snapshot);
void WriteVtkSnapshot(const std::string& stem, const State& state);

}  // namespace agglofit::engine
