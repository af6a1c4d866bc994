#pragma once
// Measurements of a state that do not change it.
#include <cstdint>

#include "agglofit/engine/state.h"

namespace agglofit::engine {

struct KineticEnergy {
  double translational = 0.0;  // [J]
  double rotational = 0.0;     // [J]
  double total() const { return translational + rotational; }
};

KineticEnergy ComputeKineticEnergy(const Particles& p);
Vec3 TotalMomentum(const Particles& p);
// Number of touching particle pairs (centre distance below ri + rj).
std::size_t CountTouchingPairs(const State& s);
// Contacts per particle 2 C / N, rattlers included (the peers' definition).
double ContactsPerParticle(const State& s);
// FNV-1a 64 over the bits of positions, velocities and angular velocities: equal hashes mean
// bit-identical trajectories.
std::uint64_t TrajectoryHash(const Particles& p);

// FNV-1a 64 of a byte range, continuing from `h`.
std::uint64_t Fnv1a(const void* data, std::size_t bytes, std::uint64_t h = 14695981039346656037ull);

}  // namespace agglofit::engine
