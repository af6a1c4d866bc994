#pragma once
// A permutation applied to parallel arrays in place, cycle by cycle: re-ordering the particles, their
// wall histories, the bonds or the carried contact histories then needs one bit per element of
// scratch instead of a copy of the largest array.
#include <cstdint>
#include <tuple>
#include <type_traits>
#include <vector>

namespace agglofit::engine::detail {

// Position k of every array takes the element now at from[k]; `from` is a permutation of 0..n-1 and
// every array has n elements.
template <class... Array>
void GatherInPlace(const std::vector<std::uint32_t>& from, Array&... a) {
  const std::size_t n = from.size();
  std::vector<bool> placed(n, false);
  for (std::size_t start = 0; start < n; ++start) {
    if (placed[start] || from[start] == start) continue;
    auto held = std::make_tuple(a[start]...);
    std::size_t k = start;
    for (;;) {
      placed[k] = true;
      const std::size_t next = from[k];
      if (next == start) break;
      ((a[k] = a[next]), ...);
      k = next;
    }
    std::tie(a[k]...) = held;
  }
}

// Position k of every array takes the element now at order[k]: in place when `order` is a permutation
// (as long as the arrays), otherwise (a selection, shorter) into fresh arrays of order.size().
template <class... Array>
void Reorder(const std::vector<std::uint32_t>& order, Array&... a) {
  if (((order.size() == a.size()) && ...)) {
    GatherInPlace(order, a...);
    return;
  }
  auto select = [&](auto& array) {
    std::remove_reference_t<decltype(array)> out(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) out[k] = array[order[k]];
    array.swap(out);
  };
  (select(a), ...);
}

}  // namespace agglofit::engine::detail
