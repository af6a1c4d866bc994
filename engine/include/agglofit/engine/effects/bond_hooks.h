#pragma once
// The engine's hook points for physics beyond the paper's parallel bonds (the effects of
// protocol/effects/). An extension is a constant object held by the model; it keeps no state of its
// own (the state it needs lives in the bond records, which are checkpointed), so it is safe to call
// from every thread. With no extension the engine runs the paper's bonds bit for bit.
//   OnCreate:          once per bond as the bonds form; may change the bond's radius, stiffness and
//                      strength (its per-bond properties, e.g. a Weibull spread of sigma_c).
//   OnStrengthReached: when the bond's stress has passed its strength in this step (mode says which
//                      criterion, Eq. 11); returns true to break it (the paper's sudden loss) or false
//                      to keep it with the loads it leaves in the record (e.g. softening: it
//                      scales the loads back to what the bond still carries and raises its damage,
//                      parallel_bond.h).
//   AddLoads:          every step, for every bond still intact after its update, with the bond's
//                      kinematics: may add loads that are not stored in the record (e.g. a dashpot
//                      beside the bond's springs). They act on the particles and count in the
//                      measured stresses, but not in the break criterion of this step. With no
//                      extension the bond pass does not call it. An extension that adds loads says so
//                      in AddsLoads: the bond pass then stores each bond's j side for the particle
//                      pass (otherwise the particle pass recomputes it from the record, and the
//                      velocities it kicks are not what AddLoads saw).
//   DashpotTime:       the largest time constant c / k of the dashpots that AddLoads puts beside the
//                      bond's springs [s]: the time-step guard (time_step_guard.h) counts them.
#include <cstdint>

#include "agglofit/engine/laws/parallel_bond.h"

namespace agglofit::engine {

// Where a bond forms: its pair, their radii, the overlap, a seed for its own random draws (derived
// from the bond model's seed and the two particle ids), and the tablet it forms in: the mean overlap
// of all the pairs bonding with it and the mean particle radius (for properties that follow the
// tablet's compaction rather than the pair's own).
struct BondSite {
  std::int64_t id_i = 0, id_j = 0;  // stable particle ids
  double r_i = 0.0, r_j = 0.0;      // [m]
  double overlap = 0.0;             // delta_n at creation [m]
  std::uint64_t seed = 0;
  double tablet_mean_overlap = 0.0;  // [m]
  double tablet_mean_radius = 0.0;   // [m]
};

// How an intact bond moves in this step (conventions of contact_geometry.h).
struct BondKinematics {
  Vec3 n;                  // unit normal, i -> j
  Vec3 v_rel;              // velocity of j's contact point relative to i's [m/s]
  Vec3 w_rel;              // spin of j relative to i, w_j - w_i [rad/s]
  double r_i = 0.0, r_j = 0.0;  // [m]
  double dt = 0.0;         // [s]
};

class BondHooks {
 public:
  virtual ~BondHooks() = default;
  virtual void OnCreate(const BondSite& /*site*/, ParallelBondState& /*bond*/) const {}
  virtual bool OnStrengthReached(ParallelBondState& /*bond*/, BondBreak /*mode*/) const { return true; }
  virtual void AddLoads(const BondKinematics& /*k*/, const ParallelBondState& /*bond*/, ContactResult& /*out*/) const {}
  virtual bool AddsLoads() const { return false; }
  virtual double DashpotTime() const { return 0.0; }
};

// A 64-bit mix of a seed and a pair of ids (SplitMix64 finaliser): independent draws per bond.
inline std::uint64_t MixSeed(std::uint64_t seed, std::int64_t a, std::int64_t b) {
  auto mix = [](std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  std::uint64_t h = mix(seed + 0x9e3779b97f4a7c15ULL);
  h = mix(h ^ static_cast<std::uint64_t>(a));
  return mix(h ^ static_cast<std::uint64_t>(b));
}

}  // namespace agglofit::engine
