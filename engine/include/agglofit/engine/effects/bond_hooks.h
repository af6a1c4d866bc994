#pragma once
// The engine's hook points for physics beyond the paper's parallel bonds (the effects of
// protocol/effects/). An extension is a constant object held by the model; it keeps no state of its
// own (the state it needs lives in the bond records, which are checkpointed), so it is safe to call
// from every thread. With no extension the engine runs the paper's bonds bit for bit.
//   OnCreate:          once per bond as the bonds form; may change the bond's radius, stiffness and
//                      strength (its per-bond properties, e.g. a Weibull spread of sigma_c).
//   OnStrengthReached: when the bond's stress has passed its strength in this step (mode says which
//                      criterion, Eq. 11); returns true to break it (the paper's sudden loss) or false
//                      to keep it with the loads it leaves in the record (e.g. softening).
#include <cstdint>

#include "agglofit/engine/laws/parallel_bond.h"

namespace agglofit::engine {

// Where a bond forms: its pair, their radii, the overlap, and a seed for its own random draws
// (derived from the bond model's seed and the two particle ids).
struct BondSite {
  std::int64_t id_i = 0, id_j = 0;  // stable particle ids
  double r_i = 0.0, r_j = 0.0;      // [m]
  double overlap = 0.0;             // delta_n at creation [m]
  std::uint64_t seed = 0;
};

class BondHooks {
 public:
  virtual ~BondHooks() = default;
  virtual void OnCreate(const BondSite& /*site*/, ParallelBondState& /*bond*/) const {}
  virtual bool OnStrengthReached(ParallelBondState& /*bond*/, BondBreak /*mode*/) const { return true; }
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
