#pragma once
// Compressed incidence of an i-sorted list of (i, j) items (contact pairs or bonds) over particles:
// the items of particle p as i are [start[p], start[p+1]); the items where p is j are
// incoming[incoming_start[p] .. incoming_start[p+1]), in increasing item order. Gathering per particle
// in this fixed order makes every force sum independent of the number of threads.
#include <cstdint>
#include <vector>

namespace agglofit::engine {

struct PairIndex {
  std::vector<std::uint32_t> start;           // size n+1
  std::vector<std::uint32_t> incoming_start;  // size n+1
  std::vector<std::uint32_t> incoming;        // item indices

  // `first` and `second` hold i and j of every item; items must be sorted by first.
  void Build(std::size_t n_particles, const std::vector<std::uint32_t>& first,
             const std::vector<std::uint32_t>& second);
};

// Periodic image of j seen from i, one of 27 offsets in {-1,0,1}^3, coded (ox+1)*9 + (oy+1)*3 + (oz+1).
inline constexpr std::uint8_t kNoImage = 13;
inline std::uint8_t MirrorImage(std::uint8_t code) { return static_cast<std::uint8_t>(26 - code); }

}  // namespace agglofit::engine
