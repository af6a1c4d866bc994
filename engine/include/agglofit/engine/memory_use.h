#pragma once
// Where a simulation's memory goes: the allocated bytes (capacity, not size) of each array of the
// state and of the scratch kept between steps, so that a peak resident set can be read item by item.
#include <cstddef>
#include <string>
#include <vector>

#include "agglofit/engine/state.h"

namespace agglofit::engine {

struct MemoryItem {
  std::string name;
  std::size_t bytes = 0;
  std::size_t per_what = 0;  // the count the item grows with (particles, candidates, bonds, ...)
  std::string what;          // its name, e.g. "particle"
};

template <class T>
std::size_t AllocatedBytes(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}

// The arrays of a state, grouped: particles, neighbour list, its slab schedule, bonds, bond index,
// walls, positions at the last build.
std::vector<MemoryItem> StateMemory(const State& s);

std::size_t TotalBytes(const std::vector<MemoryItem>& items);

}  // namespace agglofit::engine
