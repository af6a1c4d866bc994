#pragma once
// The die curve's three branches, as compaction.png draws them: the piston's fast approach (at
// compaction.approach_speed_m_s), the compaction proper (at piston_speed_m_s) and the unloading.
// The approach ends where the piston's speed between two recorded rows drops to the compaction
// speed: the stress alone cannot tell, as falling particles can push it over the threshold early.
#include <cstddef>
#include <vector>

#include "agglofit/protocol/protocol.h"

namespace agglofit::app {

// Rows [0, approach_end] are the approach (approach_end = 0: none), [approach_end, compaction_end]
// the compaction, [compaction_end, rows - 1] the unloading (compaction_end = rows - 1: none). The
// branches share their end rows, so that the drawn lines join.
struct DieBranches {
  std::size_t approach_end = 0, compaction_end = 0;
};

DieBranches SplitDieBranches(const std::vector<protocol::CompactionRow>& rows, double approach_speed, double piston_speed);

}  // namespace agglofit::app
