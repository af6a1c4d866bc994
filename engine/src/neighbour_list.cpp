#include "agglofit/engine/neighbour_list.h"
#include "agglofit/engine/memory_use.h"
#include "agglofit/engine/parallel.h"
#include "detail/gather_in_place.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace agglofit::engine {

namespace {

bool KeyLess(std::uint32_t i1, std::uint32_t j1, std::uint32_t i2, std::uint32_t j2) {
  return i1 != i2 ? i1 < i2 : j1 < j2;
}

// Resizes to n; storage that must grow grows to n and a sixteenth: the vector's own doubling would
// leave up to half of the list's largest arrays unused.
template <class T>
void GrowTo(std::vector<T>& a, std::size_t n) {
  if (n > a.capacity()) a.reserve(n + n / 16);
  a.resize(n);
}

}  // namespace

void PairList::KeepLiveOnly() {
  std::size_t kept = 0;
  for (std::size_t k = 0; k < first.size(); ++k) {
    if (!IsLive(history[k])) continue;
    first[kept] = first[k];
    second[kept] = second[k];
    history[kept] = history[k];
    ++kept;
  }
  // Shrunk, not freed: the next build fills the same storage.
  first.resize(kept);
  second.resize(kept);
  history.resize(kept);
  image.clear();
  schedule.start.clear();
  schedule.pairs.clear();
  schedule.strip_start.clear();
}

void PairList::RenameLive(const std::vector<std::uint32_t>& new_index_of_old) {
  const std::size_t n = first.size();
  for (std::size_t k = 0; k < n; ++k) {
    first[k] = new_index_of_old[first[k]];
    second[k] = new_index_of_old[second[k]];
    if (first[k] > second[k]) {
      // Seen from the other particle: xi is the elongation of j relative to i.
      std::swap(first[k], second[k]);
      history[k].xi = -history[k].xi;
    }
  }
  std::vector<std::uint32_t> from(n);  // position k takes the contact now at from[k]
  std::iota(from.begin(), from.end(), 0u);
  std::sort(from.begin(), from.end(),
            [&](std::uint32_t a, std::uint32_t b) { return KeyLess(first[a], second[a], first[b], second[b]); });
  detail::GatherInPlace(from, first, second, history);
}

void WrapPositions(Particles& p, const Domain& d) {
  for (int a = 0; a < 3; ++a) {
    if (!d.periodic[a]) continue;
    const double lo = d.lo[a], len = d.hi[a] - d.lo[a];
    for (Placement& pl : p.place) {
      Vec3& x = pl.x;
      if (x[a] >= lo && x[a] < lo + len) continue;
      x[a] -= len * std::floor((x[a] - lo) / len);
      if (x[a] >= lo + len) x[a] -= len;  // floor rounding at the upper edge
    }
  }
}

void ImageShifts(const Domain& d, Vec3 shifts[27]) {
  const Vec3 len = d.Length();
  for (int ox = -1; ox <= 1; ++ox)
    for (int oy = -1; oy <= 1; ++oy)
      for (int oz = -1; oz <= 1; ++oz) {
        Vec3 s(d.periodic[0] ? ox * len.x() : 0.0, d.periodic[1] ? oy * len.y() : 0.0,
               d.periodic[2] ? oz * len.z() : 0.0);
        shifts[(ox + 1) * 9 + (oy + 1) * 3 + (oz + 1)] = s;
      }
}

namespace {

struct Grid {
  Vec3 origin;
  Vec3 cell_len;
  int n[3];
  // Axes from slowest to fastest in the flat cell index: the two with most cells first, so that a
  // block of the schedule (fixed cells on those two axes) is one contiguous range of cells.
  int order[3] = {2, 1, 0};
  std::vector<std::uint32_t> cell_start;      // size cells+1
  std::vector<std::uint32_t> cell_particles;  // particle indices, stable by cell
  std::vector<std::uint32_t> cell_of;         // per particle

  int Coord(double x, int a) const {
    int c = static_cast<int>(std::floor((x - origin[a]) / cell_len[a]));
    return std::clamp(c, 0, n[a] - 1);
  }
  std::uint32_t Flat(int cx, int cy, int cz) const {
    const int c[3] = {cx, cy, cz};
    return static_cast<std::uint32_t>((c[order[0]] * n[order[1]] + c[order[1]]) * n[order[2]] + c[order[2]]);
  }
  int CellCoord(std::uint32_t flat, int axis) const {
    const int c2 = static_cast<int>(flat % n[order[2]]);
    flat /= n[order[2]];
    const int c1 = static_cast<int>(flat % n[order[1]]);
    const int c0 = static_cast<int>(flat / n[order[1]]);
    return axis == order[0] ? c0 : axis == order[1] ? c1 : c2;
  }
};

Grid BuildGrid(const Particles& p, const Domain& d, double skin) {
  Grid g;
  const std::size_t np = p.size();
  const double r_max = np ? std::max_element(p.place.begin(), p.place.end(), [](const Placement& a, const Placement& b) { return a.r < b.r; })->r : 0.0;
  double cell = 2.0 * r_max + skin;
  Vec3 lo, hi;
  for (int a = 0; a < 3; ++a) {
    if (d.periodic[a]) {
      lo[a] = d.lo[a];
      hi[a] = d.hi[a];
    } else {
      lo[a] = np ? p.x(0)[a] : 0.0;
      hi[a] = lo[a];
      for (const Placement& pl : p.place) {
        lo[a] = std::min(lo[a], pl.x[a]);
        hi[a] = std::max(hi[a], pl.x[a]);
      }
    }
  }
  // Keep the grid at most a few cells per particle, whatever the extent of open axes.
  for (;;) {
    double cells = 1.0;
    for (int a = 0; a < 3; ++a) cells *= std::max(1.0, std::floor((hi[a] - lo[a]) / cell));
    if (cells <= 4.0 * static_cast<double>(np) + 64.0) break;
    cell *= 1.25;
  }
  for (int a = 0; a < 3; ++a) {
    const double ext = hi[a] - lo[a];
    g.n[a] = std::max(1, static_cast<int>(std::floor(ext / cell)));
    if (d.periodic[a] && g.n[a] < 3)
      throw std::runtime_error("periodic box too small along axis " + std::to_string(a) + ": " +
                               std::to_string(ext) + " m, need at least 3 x (2 r_max + skin) = " +
                               std::to_string(3 * cell) + " m");
    g.origin[a] = lo[a];
    g.cell_len[a] = g.n[a] > 1 ? ext / g.n[a] : std::max(ext, cell);
  }
  std::sort(g.order, g.order + 3, [&](int a, int b) { return g.n[a] != g.n[b] ? g.n[a] > g.n[b] : a > b; });
  const std::size_t ncells = static_cast<std::size_t>(g.n[0]) * g.n[1] * g.n[2];
  g.cell_of.resize(np);
  g.cell_start.assign(ncells + 1, 0);
  for (std::size_t i = 0; i < np; ++i) {
    const Vec3& x = p.x(i);
    g.cell_of[i] = g.Flat(g.Coord(x.x(), 0), g.Coord(x.y(), 1), g.Coord(x.z(), 2));
    ++g.cell_start[g.cell_of[i]];
  }
  // cell_start[c] is first the end of cell c; placing the particles backwards, each at its cell's
  // end moved down by one, leaves it the start (and the order within a cell stable) without a
  // second array of cell offsets.
  for (std::size_t c = 1; c <= ncells; ++c) g.cell_start[c] += g.cell_start[c - 1];
  g.cell_particles.resize(np);
  for (std::size_t i = np; i-- > 0;) g.cell_particles[--g.cell_start[g.cell_of[i]]] = static_cast<std::uint32_t>(i);
  return g;
}

void Schedule(const Grid& g, const Domain& d, const PairList& list, SlabSchedule& s) {
  const int axis = g.order[0];  // slowest in the cell index, most cells
  const int n = g.n[axis];
  const bool wrap = d.periodic[axis];
  std::vector<std::int32_t> slab(g.cell_of.size());
  for (std::size_t p = 0; p < g.cell_of.size(); ++p) slab[p] = g.CellCoord(g.cell_of[p], axis);
  // The slab a pair belongs to, taken twice (to count, to place) rather than stored per pair.
  auto slab_of = [&](std::size_t k) {
    const int si = slab[list.first[k]], sj = slab[list.second[k]];
    // Neighbouring slabs differ by one; by more only across the periodic wrap (then: the last slab).
    return static_cast<std::uint32_t>(std::abs(si - sj) > 1 && wrap ? std::max(si, sj) : std::min(si, sj));
  };
  s.start.assign(static_cast<std::size_t>(n) + 1, 0);
  for (std::size_t k = 0; k < list.size(); ++k) ++s.start[slab_of(k) + 1];
  for (int b = 0; b < n; ++b) s.start[b + 1] += s.start[b];
  GrowTo(s.pairs, list.size());
  std::vector<std::uint32_t> fill(s.start.begin(), s.start.end() - 1);
  for (std::size_t k = 0; k < list.size(); ++k) s.pairs[fill[slab_of(k)]++] = static_cast<std::uint32_t>(k);
  // Strips of at least two slabs, as equal in slab count as they can be. Their number is chosen from
  // the pair counts alone (never from the thread count) so that two threads get equal work in both
  // phases: the machines this runs on have two cores.
  auto bounds = [n](int strips, int k) { return static_cast<std::uint32_t>(static_cast<std::int64_t>(n) * k / strips); };
  auto pairs_in = [&](std::uint32_t a, std::uint32_t b) { return static_cast<double>(s.start[b] - s.start[a]); };
  // Modelled time (pairs on the busier thread, phase 1 plus phase 2) of each strip count.
  std::vector<double> time(static_cast<std::size_t>(std::max(1, n / 2)) + 1, 1e300);
  for (int strips = 1; strips <= n / 2; ++strips) {
    double half[2][2] = {{0, 0}, {0, 0}};  // [phase][thread]
    for (int k = 0; k < strips; ++k) {
      const int thread = 2 * k < strips ? 0 : 1;  // OpenMP's static split of the strips over two threads
      const std::uint32_t lo = bounds(strips, k), hi = bounds(strips, k + 1);
      half[0][thread] += pairs_in(lo, hi - 1);
      half[1][thread] += pairs_in(hi - 1, hi);
    }
    time[strips] = std::max(half[0][0], half[0][1]) + std::max(half[1][0], half[1][1]);
  }
  // The fewest strips within 5 % of the best model time: each strip's first slab and its seam find
  // their particles in the other core's cache, which pair counts do not see (on the peers' 10k
  // packing, 11 slabs: 5 strips, the best by pairs, ran 6 % slower than 2 or 4).
  const double best_time = *std::min_element(time.begin() + 1, time.end());
  int best = 1;
  while (time[best] > 1.05 * best_time) ++best;
  s.strip_start.resize(static_cast<std::size_t>(best) + 1);
  for (int k = 0; k <= best; ++k) s.strip_start[k] = bounds(best, k);
}

struct Candidate {
  std::uint32_t j;
  std::uint8_t image;
};

// A chunk's candidates, i by i, each i's sorted by j (5 bytes a candidate: the list build's
// largest scratch).
struct ChunkPairs {
  std::vector<std::uint32_t> count;  // per particle of the chunk
  std::vector<std::uint32_t> j;
  std::vector<std::uint8_t> image;
};

// Per-thread candidate buffers, kept between builds so that their memory is reused.
// (thread_local: concurrent simulations on other threads have their own; the workers of the
// parallel loop of a build reach the calling thread's buffers through a reference.)
thread_local std::vector<ChunkPairs> kept_chunks;

}  // namespace

PairList BuildPairList(const Particles& p, const Domain& d, double skin) {
  PairList list;
  RebuildPairList(p, d, skin, list);
  return list;
}

namespace {

// Keeps, in place and in order, the live contacts of `list` whose pair is among the chunks'
// candidates (particle by particle from 0, each one's sorted by j); the others are dropped. Every
// contact kept then has a candidate of its own, in the same order, which makes the merge from the
// back in InstallCandidates safe.
void KeepCandidatesOnly(PairList& list, const std::vector<ChunkPairs>& chunks) {
  const std::size_t n = list.first.size();
  std::size_t r = 0, kept = 0;
  std::uint32_t i = 0;
  for (const ChunkPairs& c : chunks) {
    std::size_t s = 0;
    for (std::uint32_t cnt : c.count) {
      for (std::uint32_t q = 0; q < cnt; ++q, ++s) {
        const std::uint32_t j = c.j[s];
        while (r < n && KeyLess(list.first[r], list.second[r], i, j)) ++r;
        if (r < n && list.first[r] == i && list.second[r] == j) {
          list.first[kept] = i;
          list.second[kept] = j;
          list.history[kept] = list.history[r];
          ++kept;
          ++r;
        }
      }
      ++i;
    }
  }
  list.first.resize(kept);
  list.second.resize(kept);
  list.history.resize(kept);
}

// Writes the chunks' candidates into `list`, which holds the live contacts to carry over (each with
// a candidate of its own, KeepCandidatesOnly), from the back: the contact that candidate k takes sits
// at an index <= k, so it is read before its place is overwritten.
void InstallCandidates(PairList& list, const std::vector<ChunkPairs>& chunks, std::size_t np) {
  std::size_t total = 0;
  for (const ChunkPairs& c : chunks) total += c.j.size();
  std::size_t live = list.first.size();  // contacts [0, live) are still to be taken
  GrowTo(list.first, total);
  GrowTo(list.second, total);
  GrowTo(list.image, total);
  GrowTo(list.history, total);
  std::size_t k = total;
  auto i = static_cast<std::uint32_t>(np);
  for (auto c = chunks.rbegin(); c != chunks.rend(); ++c) {
    std::size_t s = c->j.size();
    for (auto cnt = c->count.rbegin(); cnt != c->count.rend(); ++cnt) {
      --i;
      for (std::uint32_t q = 0; q < *cnt; ++q) {
        --s;
        --k;
        const std::uint32_t j = c->j[s];
        ContactHistory h{};
        if (live > 0 && list.first[live - 1] == i && list.second[live - 1] == j) h = list.history[--live];
        list.first[k] = i;
        list.second[k] = j;
        list.image[k] = c->image[s];
        list.history[k] = h;
      }
    }
  }
}

}  // namespace

void RebuildPairList(const Particles& p, const Domain& d, double skin, PairList& list, int team) {
  list.KeepLiveOnly();
  Grid g = BuildGrid(p, d, skin);
  const std::size_t np = p.size();
  Vec3 shifts[27];
  ImageShifts(d, shifts);

  if (team <= 0) team = omp_get_max_threads();
  const int n_chunks = static_cast<std::int64_t>(np) < kParallelMin ? 1 : std::max(1, team);
  std::vector<ChunkPairs>& chunks = kept_chunks;
  chunks.resize(n_chunks);
#pragma omp parallel for num_threads(n_chunks) schedule(static, 1)
  for (int c = 0; c < n_chunks; ++c) {
    const std::size_t begin = np * c / n_chunks, end = np * (c + 1) / n_chunks;
    ChunkPairs& out = chunks[c];
    out.count.assign(end - begin, 0);
    out.j.clear();
    out.image.clear();
    std::vector<Candidate> local;
    struct StencilCell {
      std::uint32_t cell;
      std::uint8_t image;
    };
    StencilCell stencil[27];
    int stencil_size = 0;
    std::uint32_t stencil_of = std::numeric_limits<std::uint32_t>::max();
    for (std::size_t i = begin; i < end; ++i) {
      if (g.cell_of[i] != stencil_of) {  // particles sorted by cell share their stencil
        stencil_of = g.cell_of[i];
        stencil_size = 0;
        int ci[3];
        for (int a = 0; a < 3; ++a) ci[a] = g.CellCoord(stencil_of, a);
        for (int oz = -1; oz <= 1; ++oz)
          for (int oy = -1; oy <= 1; ++oy)
            for (int ox = -1; ox <= 1; ++ox) {
              const int o[3] = {ox, oy, oz};
              int cc[3], img[3];
              bool skip = false;
              for (int a = 0; a < 3 && !skip; ++a) {
                cc[a] = ci[a] + o[a];
                img[a] = 0;
                if (g.n[a] == 1 && o[a] != 0) skip = true;  // the single cell is visited once
                else if (cc[a] < 0) {
                  if (d.periodic[a]) { cc[a] += g.n[a]; img[a] = -1; } else skip = true;
                } else if (cc[a] >= g.n[a]) {
                  if (d.periodic[a]) { cc[a] -= g.n[a]; img[a] = 1; } else skip = true;
                }
              }
              if (skip) continue;
              stencil[stencil_size++] = {g.Flat(cc[0], cc[1], cc[2]),
                                         static_cast<std::uint8_t>((img[0] + 1) * 9 + (img[1] + 1) * 3 + (img[2] + 1))};
            }
      }
      local.clear();
      const Vec3 xi = p.x(i);
      const double ri = p.r(i);
      for (int q = 0; q < stencil_size; ++q) {
        const std::uint32_t cell = stencil[q].cell;
        const std::uint32_t cell_end = g.cell_start[cell + 1];
        // A cell lists its particles in increasing index: skip it whole when all are <= i
        // (with particles sorted by cell, that is half of the stencil).
        if (cell_end == g.cell_start[cell] || g.cell_particles[cell_end - 1] <= i) continue;
        const Vec3 shift = shifts[stencil[q].image];
        for (std::uint32_t s = g.cell_start[cell]; s < cell_end; ++s) {
          const std::uint32_t j = g.cell_particles[s];
          if (j <= i) continue;
          const double cut = ri + p.r(j) + skin;
          if ((p.x(j) + shift - xi).squaredNorm() < cut * cut) local.push_back({j, stencil[q].image});
        }
      }
      std::sort(local.begin(), local.end(), [](const Candidate& a, const Candidate& b) { return a.j < b.j; });
      out.count[i - begin] = static_cast<std::uint32_t>(local.size());
      for (const Candidate& cand : local) {
        out.j.push_back(cand.j);
        out.image.push_back(cand.image);
      }
    }
  }

  // Only the particles' cells are needed from here on (by the schedule).
  std::vector<std::uint32_t>().swap(g.cell_start);
  std::vector<std::uint32_t>().swap(g.cell_particles);
  KeepCandidatesOnly(list, chunks);
  InstallCandidates(list, chunks, np);
  Schedule(g, d, list, list.schedule);
}

std::size_t PairListBuildScratchBytes() {
  std::size_t bytes = AllocatedBytes(kept_chunks);
  for (const ChunkPairs& c : kept_chunks)
    bytes += AllocatedBytes(c.count) + AllocatedBytes(c.j) + AllocatedBytes(c.image);
  return bytes;
}

std::vector<std::uint32_t> CellOrder(const Particles& p, const Domain& d, double skin) {
  return BuildGrid(p, d, skin).cell_particles;
}

}  // namespace agglofit::engine
