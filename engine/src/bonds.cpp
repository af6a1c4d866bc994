#include "agglofit/engine/bonds.h"

#include <algorithm>

namespace agglofit::engine {

std::size_t Bonds::CountIntact() const {
  return static_cast<std::size_t>(std::count(intact.begin(), intact.end(), std::uint8_t{1}));
}

void Bonds::Reindex(std::size_t n_particles) {
  index.Build(n_particles, first, second);
  force_on_j.assign(size(), Vec3::Zero());
  torque_j.assign(size(), Vec3::Zero());
  broke_now.assign(size(), 0);
}

void Bonds::Remap(const std::vector<std::uint32_t>& new_index_of_old, std::size_t n_particles) {
  struct Entry {
    std::uint32_t i, j;
    std::uint8_t image, intact;
    ParallelBondState s;
  };
  std::vector<Entry> e(size());
  for (std::size_t k = 0; k < size(); ++k) {
    Entry x{new_index_of_old[first[k]], new_index_of_old[second[k]], image[k], intact[k], state[k]};
    if (x.i > x.j) {
      // Seen from the other particle: same normal force and twist, opposite shear force and bending.
      std::swap(x.i, x.j);
      x.image = MirrorImage(x.image);
      x.s.ft = -x.s.ft;
      x.s.mt = -x.s.mt;
    }
    e[k] = x;
  }
  std::sort(e.begin(), e.end(), [](const Entry& a, const Entry& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
  for (std::size_t k = 0; k < e.size(); ++k) {
    first[k] = e[k].i;
    second[k] = e[k].j;
    image[k] = e[k].image;
    intact[k] = e[k].intact;
    state[k] = e[k].s;
  }
  Reindex(n_particles);
}

}  // namespace agglofit::engine
