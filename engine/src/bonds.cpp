#include "agglofit/engine/bonds.h"
#include "detail/gather_in_place.h"

#include <algorithm>
#include <numeric>

namespace agglofit::engine {

std::size_t Bonds::CountIntact() const {
  return static_cast<std::size_t>(std::count(intact.begin(), intact.end(), std::uint8_t{1}));
}

void Bonds::Reindex(std::size_t n_particles) {
  index.Build(n_particles, first, second);
  if (!force_on_j.empty()) {
    force_on_j.assign(size(), Vec3::Zero());
    torque_j.assign(size(), Vec3::Zero());
  }
  broke_now.assign(size(), 0);
}

void Bonds::Remap(const std::vector<std::uint32_t>& new_index_of_old, std::size_t n_particles) {
  const std::size_t n = size();
  for (std::size_t k = 0; k < n; ++k) {
    std::uint32_t i = new_index_of_old[first[k]], j = new_index_of_old[second[k]];
    if (i > j) {
      // Seen from the other particle: same normal force and twist, opposite shear force and bending.
      std::swap(i, j);
      image[k] = MirrorImage(image[k]);
      state[k].ft = -state[k].ft;
      state[k].mt = -state[k].mt;
    }
    first[k] = i;
    second[k] = j;
  }
  // Sorted by (i, j) in place: a sorted copy of the bond states would be the bonded stage's largest
  // transient allocation (0.5 kB per particle).
  std::vector<std::uint32_t> from(n);  // position k takes the bond now at from[k]
  std::iota(from.begin(), from.end(), 0u);
  std::sort(from.begin(), from.end(), [&](std::uint32_t a, std::uint32_t b) {
    return first[a] != first[b] ? first[a] < first[b] : second[a] < second[b];
  });
  detail::GatherInPlace(from, first, second, image, intact, state);
  Reindex(n_particles);
}

}  // namespace agglofit::engine
