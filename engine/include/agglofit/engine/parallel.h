#pragma once
// Loops over fewer items than this run on one thread: forking and joining a team costs more than
// it saves, and much more when the machine is oversubscribed. Results do not depend on it (every
// parallel loop of the engine gives the same bits on any number of threads).
#include <cstdint>

namespace agglofit::engine {

inline constexpr std::int64_t kParallelMin = 512;

}  // namespace agglofit::engine
