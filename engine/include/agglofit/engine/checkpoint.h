#pragma once
// Checkpoints: the whole State in a versioned binary file with a checksum.
//
// Layout: 16-byte magic "AGGLOFIT-CKPT\0\0\0", u32 format version, u64 payload length, payload,
// u64 FNV-1a of the payload. The payload holds a metadata string (the caller's, e.g. the resolved
// configuration as JSON) and every field of the State, including the neighbour list and the
// positions at its build, so continuing from a checkpoint is bit-exact with an uninterrupted run.
// Files are written to a temporary name and renamed, so a crash never leaves a half-written file
// under the final name. Little-endian hosts only (the format stores native doubles).
#include <stdexcept>
#include <string>

#include "agglofit/engine/state.h"

namespace agglofit::engine {

// 2: walls carry radial_speed; 3: each bond carries its own strength; 4: each bond carries its damage
// (ParallelBondState::damage). A version-2 file without bonds (a prepared tablet) reads the same in
// version 3, so it is still read; a version-3 file reads with every bond undamaged.
inline constexpr std::uint32_t kCheckpointVersion = 4;
inline constexpr std::uint32_t kOldestReadableCheckpointVersion = 2;

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

void SaveCheckpoint(const std::string& path, const State& state, const std::string& metadata = "");

struct LoadedCheckpoint {
  State state;
  std::string metadata;
};
// Throws CheckpointError naming the file and what is wrong (missing, not a checkpoint, other
// version, truncated, checksum mismatch, or contents that CheckStateConsistent refuses).
LoadedCheckpoint LoadCheckpoint(const std::string& path);

// Throws CheckpointError naming `where` and the field unless every array length agrees with the
// particle count, every particle, pair and strip index is in range, every enum is one of its values
// and every number is finite (radii and masses positive): what the step loop relies on unchecked.
void CheckStateConsistent(const State& state, const std::string& where);

}  // namespace agglofit::engine
