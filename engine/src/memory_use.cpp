#include "agglofit/engine/memory_use.h"

#include <numeric>

namespace agglofit::engine {

std::vector<MemoryItem> StateMemory(const State& s) {
  const Particles& p = s.particles;
  const PairList& l = s.pairs;
  const Bonds& b = s.bonds;
  const std::size_t n = p.size(), pairs = l.size(), bonds = b.size();
  std::size_t walls = 0;
  for (const Wall& w : s.walls) walls += AllocatedBytes(w.history);
  return {
      {"particles (place, motion, load, mass, id)",
       AllocatedBytes(p.place) + AllocatedBytes(p.motion) + AllocatedBytes(p.load) + AllocatedBytes(p.mass) +
           AllocatedBytes(p.id),
       n, "particle"},
      {"positions at the last list build", AllocatedBytes(s.x_at_build), n, "particle"},
      {"candidate pairs (i, j, image, history)",
       AllocatedBytes(l.first) + AllocatedBytes(l.second) + AllocatedBytes(l.image) + AllocatedBytes(l.history),
       pairs, "candidate"},
      {"slab schedule", AllocatedBytes(l.schedule.start) + AllocatedBytes(l.schedule.pairs) +
                            AllocatedBytes(l.schedule.strip_start),
       pairs, "candidate"},
      {"bonds (i, j, image, state, flags)",
       AllocatedBytes(b.first) + AllocatedBytes(b.second) + AllocatedBytes(b.image) + AllocatedBytes(b.state) +
           AllocatedBytes(b.intact) + AllocatedBytes(b.broke_now),
       bonds, "bond"},
      {"bonds' j-side loads", AllocatedBytes(b.force_on_j) + AllocatedBytes(b.torque_j), bonds, "bond"},
      {"bond index", AllocatedBytes(b.index.start) + AllocatedBytes(b.index.incoming_start) +
                         AllocatedBytes(b.index.incoming),
       bonds, "bond"},
      {"bond break log", AllocatedBytes(b.breaks), b.breaks.size(), "break"},
      {"wall contact histories", walls, n, "particle"},
  };
}

std::size_t TotalBytes(const std::vector<MemoryItem>& items) {
  return std::accumulate(items.begin(), items.end(), std::size_t{0},
                         [](std::size_t t, const MemoryItem& m) { return t + m.bytes; });
}

}  // namespace agglofit::engine
