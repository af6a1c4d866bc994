#include "agglofit/engine/pair_index.h"

namespace agglofit::engine {

void PairIndex::Build(std::size_t n, const std::vector<std::uint32_t>& first,
                      const std::vector<std::uint32_t>& second) {
  start.assign(n + 1, 0);
  incoming_start.assign(n + 1, 0);
  for (std::size_t k = 0; k < first.size(); ++k) {
    ++start[first[k] + 1];
    ++incoming_start[second[k] + 1];
  }
  for (std::size_t p = 0; p < n; ++p) {
    start[p + 1] += start[p];
    incoming_start[p + 1] += incoming_start[p];
  }
  incoming.resize(first.size());
  std::vector<std::uint32_t> fill(incoming_start.begin(), incoming_start.end() - 1);
  for (std::size_t k = 0; k < second.size(); ++k) incoming[fill[second[k]]++] = static_cast<std::uint32_t>(k);
}

}  // namespace agglofit::engine
