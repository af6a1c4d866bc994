#include "die_branches.h"

#include <cmath>

namespace agglofit::app {

DieBranches SplitDieBranches(const std::vector<protocol::CompactionRow>& rows, double approach_speed, double piston_speed) {
  DieBranches b;
  if (rows.empty()) return b;
  // The last row of the compaction stage.
  std::size_t last = 0;
  while (last + 1 < rows.size() && rows[last + 1].stage == protocol::Stage::kCompaction) ++last;
  b.compaction_end = last;
  if (!(approach_speed > piston_speed)) return b;
  // A row belongs to the approach while the piston reached it faster than halfway (in ln) between
  // the two speeds.
  const double between = std::sqrt(approach_speed * piston_speed);
  for (std::size_t k = 1; k <= last; ++k) {
    const double dt = rows[k].time - rows[k - 1].time;
    if (dt <= 0.0 || std::abs(rows[k].piston_z - rows[k - 1].piston_z) / dt < between) break;
    b.approach_end = k;
  }
  return b;
}

}  // namespace agglofit::app
