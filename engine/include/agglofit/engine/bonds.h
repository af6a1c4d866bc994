#pragma once
// The parallel bonds of a sample: created once between every overlapping pair (SPEC "Parallel bonds"),
// advanced by the parallel-bond law, never re-formed after breaking. Each break is recorded.
#include <cstdint>
#include <string>
#include <vector>

#include "agglofit/engine/laws/parallel_bond.h"
#include "agglofit/engine/pair_index.h"

namespace agglofit::engine {

struct BondBreakEvent {
  std::int64_t id_i, id_j;  // stable particle ids
  Vec3 position;            // bond centre at the break [m]
  double time;              // [s]
  std::int64_t step;
  BondBreak mode;
};

struct Bonds {
  std::vector<std::uint32_t> first, second;  // particle indices, i < j, sorted by (i, j)
  std::vector<std::uint8_t> image;           // periodic image of j relative to i
  std::vector<ParallelBondState> state;
  std::vector<std::uint8_t> intact;
  std::vector<std::uint8_t> broke_now;       // BondBreak of this step, gathered into the log in order
  PairIndex index;
  // j side of the last evaluation, stored only while an extension adds loads beside the springs
  // (BondModel::HooksAddLoads); otherwise empty, and the j side is the record's (detail/bond_loads.h).
  std::vector<Vec3> force_on_j, torque_j;
  std::vector<BondBreakEvent> breaks;
  bool formed = false;

  std::size_t size() const { return first.size(); }
  std::size_t CountIntact() const;
  // Rebuilds the index and scratch after first/second changed.
  void Reindex(std::size_t n_particles);
  // Renames particles by old -> new index (keeping i < j, reversing the vector state of swapped bonds).
  void Remap(const std::vector<std::uint32_t>& new_index_of_old, std::size_t n_particles);
};

}  // namespace agglofit::engine
