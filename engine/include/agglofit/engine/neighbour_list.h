#pragma once
// Verlet neighbour list on a uniform cell grid, and the persistent contact records it carries.
//
// Candidate pairs (i < j, centre distance below ri + rj + skin) are found by a counting-sort cell grid
// (cell edge >= 2 r_max + skin) and stored sorted by (i, j). Each candidate owns the history of its
// contact; the history is erased when the two spheres separate, so a record's history is exactly that
// of the contact keyed by the ordered pair (i, j). At a rebuild the live (non-zero) histories are
// carried over to the new list by a merge on (i, j) -- nothing is remapped through list slots -- and
// a zero history is indistinguishable from a new contact. The list is rebuilt when some particle has
// moved more than skin/2 since the last build (or every `rebuild_every` steps when that is set).
//
// Deterministic parallel forces without a gather pass. The grid's slowest axis (the one with most
// cells) cuts the sample into slabs one cell thick; a pair only joins neighbouring slabs and belongs
// to the lower one (the last slab for a pair across the periodic wrap), so the pass over slab s
// touches the particles of slabs s and s+1 only. The slabs are grouped into strips of at least two
// slabs, their number chosen from the list alone (pair counts, never the thread count). Phase 1 runs, in every strip at once, the passes of all its slabs but
// the last, in slab order; phase 2 runs the strips' last slabs (the seams) at once. Concurrent passes
// never share a particle, and each particle receives its (at most two) passes in an order that does
// not depend on the number of threads: every force sum is bit-identical on any number of threads.
// A thread walks its strip slab after slab, so each particle's data is fetched once per step and
// reused from cache by the next pass; with particles sorted by cell a strip is one index range.
#include <array>
#include <cstdint>
#include <vector>

#include "agglofit/engine/domain.h"
#include "agglofit/engine/laws/contact_geometry.h"
#include "agglofit/engine/pair_index.h"
#include "agglofit/engine/particles.h"

namespace agglofit::engine {

struct SlabSchedule {
  std::vector<std::uint32_t> start;  // pairs of slab s: pairs[start[s] .. start[s+1]), increasing
  std::vector<std::uint32_t> pairs;
  // Strip k runs slabs [strip_start[k], strip_start[k+1] - 1) in phase 1 and slab strip_start[k+1] - 1
  // in phase 2.
  std::vector<std::uint32_t> strip_start;
};

struct PairList {
  std::vector<std::uint32_t> first;   // i of each candidate (sorted)
  std::vector<std::uint32_t> second;  // j of each candidate, > i, sorted within each i
  std::vector<std::uint8_t> image;    // periodic image of j relative to i
  std::vector<ContactHistory> history;
  SlabSchedule schedule;

  std::size_t size() const { return first.size(); }
  // Keeps only the live contacts (a history that is not zero), in place and in (i, j) order. The
  // list is then the set of histories a rebuild carries over, and nothing else: its images and
  // schedule are cleared, and it is not a list to evaluate forces on until RebuildPairList.
  void KeepLiveOnly();
  // Renames the particles of the live contacts (after KeepLiveOnly) by old -> new index, keeping
  // i < j: a swapped key reverses the tangential spring (xi is the elongation of j relative to i).
  // Re-sorts them by (i, j) in place.
  void RenameLive(const std::vector<std::uint32_t>& new_index_of_old);
};

// Builds the candidate list for the current positions (already wrapped into periodic axes) into
// `list`, carrying over the histories `list` holds for the current particle numbering: a list of
// these particles, or its live contacts (KeepLiveOnly, RenameLive). A history whose pair is not a
// candidate any more belongs to spheres farther apart than the cutoff, which cannot be touching, and
// is dropped. The histories are carried in the list's own storage, by a merge from its back, so a
// rebuild allocates only the cell grid (and grows the list's arrays when it has more candidates
// than ever before). On `team` threads (0: the OpenMP limit; the list does not depend on it).
void RebuildPairList(const Particles& p, const Domain& d, double skin, PairList& list, int team = 0);
// A new list, without histories.
PairList BuildPairList(const Particles& p, const Domain& d, double skin);

// Bytes of the candidate buffers RebuildPairList keeps, on the calling thread, for its next build.
std::size_t PairListBuildScratchBytes();

// Grid-cell order of the particles (stable), for re-sorting particles so that neighbours are close in
// memory. order[k] is the old index of the particle that goes to index k.
std::vector<std::uint32_t> CellOrder(const Particles& p, const Domain& d, double skin);

// Wraps positions into [lo, hi) on the periodic axes.
void WrapPositions(Particles& p, const Domain& d);

// The 27 image shifts for the current box (zero on open axes).
void ImageShifts(const Domain& d, Vec3 shifts[27]);

}  // namespace agglofit::engine
