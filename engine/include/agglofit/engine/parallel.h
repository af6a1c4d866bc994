#pragma once
// Loops over fewer items than this run on one thread: forking and joining a team costs more than
// it saves, and much more when the machine is oversubscribed. Results do not depend on it (every
// parallel loop of the engine gives the same bits on any number of threads).
#include <cstdint>

namespace agglofit::engine {

inline constexpr std::int64_t kParallelMin = 512;

// The team of a loop over `items` items: `team`, or 1 below `min`. The engine's regions say
// num_threads(TeamFor(...)) rather than num_threads(team) if (...): with clang's libomp (14) a region
// whose if clause is false passes its num_threads on to the next region of the thread, so any
// region without a num_threads clause after it (a caller's, tablets one per thread) got that team.
inline int TeamFor(std::int64_t items, int team, std::int64_t min = kParallelMin) { return items >= min ? team : 1; }

}  // namespace agglofit::engine
