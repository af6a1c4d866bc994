#pragma once
// Initial packings: random sequential addition (non-overlapping random insertion) in a box or a
// cylinder, and a dense periodic packing made the way the peers' benchmark makes it (RSA at a loose
// solid fraction, frictionless homothetic shrink of the periodic cube under drag, relaxation, then
// friction on and more relaxation), so that agglofit can time the same kind of state.
#include <cstdint>
#include <functional>
#include <vector>

#include "agglofit/engine/model_config.h"
#include "agglofit/engine/state.h"

namespace agglofit::engine {

// A region for insertion: an axis-aligned box, optionally restricted to a vertical cylinder.
struct InsertionRegion {
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
  bool cylinder = false;  // the cylinder of axis z through the box centre, radius half the x extent
  std::array<bool, 3> periodic{false, false, false};
};

// Places the spheres (largest first) at random non-overlapping positions inside the region;
// throws std::runtime_error when a sphere finds no place after many tries (region too full).
std::vector<Vec3> RandomSequentialAddition(const std::vector<double>& radii, const InsertionRegion& region,
                                           Rng& rng);

// n spheres of the material's PSD placed by random sequential addition in a periodic cube sized for
// solid fraction phi, at rest.
State LoosePeriodicPacking(const Material& material, std::size_t n, double phi, Rng& rng);

struct DensePackingSpec {
  std::size_t particles = 10000;
  double phi_loose = 0.30;    // solid fraction of the random insertion
  double phi_dense = 0.665;   // target solid fraction (about 5.5 contacts per particle with this PSD)
  std::uint64_t seed = 12345;
  int shrink_steps = 6000;    // frictionless homothetic shrink
  int relax_steps = 2000;     // frictionless relaxation, then again with friction on
  double drag_kg_s = 0.05;    // background drag while shrinking and relaxing (LAMMPS fix viscous 0.05)
  // Called every 1000 steps with (stage, step, contacts per particle), for progress lines.
  std::function<void(const char*, int, double)> progress;
};

// A dense periodic packing with the peers' law (linear springs 1.2e5 N/m, dt 3e-6 s).
State BuildDensePacking(const DensePackingSpec& spec, const Material& material);

}  // namespace agglofit::engine
