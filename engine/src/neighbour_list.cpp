#include "agglofit/engine/neighbour_list.h"
#include "agglofit/engine/memory_use.h"
#include "agglofit/engine/parallel.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace agglofit::engine {

std::vector<KeyedHistory> PairList::LiveHistories() const {
  std::vector<KeyedHistory> live;
  LiveHistories(live);
  return live;
}

void PairList::LiveHistories(std::vector<KeyedHistory>& live) const {
  auto is_live = [](const ContactHistory& h) {
    return h.delta_n0 != 0.0 || h.xi.x() != 0.0 || h.xi.y() != 0.0 || h.xi.z() != 0.0;
  };
  // Counted first: at a rebuild these 40 bytes a contact sit beside the whole list, and growing
  // them by doubling would leave up to half unused.
  live.clear();
  live.reserve(static_cast<std::size_t>(std::count_if(history.begin(), history.end(), is_live)));
  for (std::size_t k = 0; k < first.size(); ++k)
    if (is_live(history[k])) live.push_back({first[k], second[k], history[k]});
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
    ++g.cell_start[g.cell_of[i] + 1];
  }
  for (std::size_t c = 0; c < ncells; ++c) g.cell_start[c + 1] += g.cell_start[c];
  g.cell_particles.resize(np);
  std::vector<std::uint32_t> fill(g.cell_start.begin(), g.cell_start.end() - 1);
  for (std::size_t i = 0; i < np; ++i) g.cell_particles[fill[g.cell_of[i]]++] = static_cast<std::uint32_t>(i);
  return g;
}

void Schedule(const Grid& g, const Domain& d, const PairList& list, SlabSchedule& s) {
  const int axis = g.order[0];  // slowest in the cell index, most cells
  const int n = g.n[axis];
  const bool wrap = d.periodic[axis];
  std::vector<std::int32_t> slab(g.cell_of.size());
  for (std::size_t p = 0; p < g.cell_of.size(); ++p) slab[p] = g.CellCoord(g.cell_of[p], axis);
  std::vector<std::uint32_t> of_pair(list.size());
  s.start.assign(static_cast<std::size_t>(n) + 1, 0);
  for (std::size_t k = 0; k < list.size(); ++k) {
    const int si = slab[list.first[k]], sj = slab[list.second[k]];
    // Neighbouring slabs differ by one; by more only across the periodic wrap (then: the last slab).
    const int lower = std::abs(si - sj) > 1 && wrap ? std::max(si, sj) : std::min(si, sj);
    of_pair[k] = static_cast<std::uint32_t>(lower);
    ++s.start[of_pair[k] + 1];
  }
  for (int b = 0; b < n; ++b) s.start[b + 1] += s.start[b];
  s.pairs.resize(list.size());
  std::vector<std::uint32_t> fill(s.start.begin(), s.start.end() - 1);
  for (std::size_t k = 0; k < list.size(); ++k) s.pairs[fill[of_pair[k]]++] = static_cast<std::uint32_t>(k);
  // Strips of at least two slabs, as equal in slab count as they can be. Their number is chosen from
  // the pair counts alone (never from the thread count) so that two threads get equal work in both
  // phases: the machines this runs on have two cores.
  auto bounds = [n](int strips, int k) { return static_cast<std::uint32_t>(static_cast<std::int64_t>(n) * k / strips); };
  auto pairs_in = [&](std::uint32_t a, std::uint32_t b) { return static_cast<double>(s.start[b] - s.start[a]); };
  int best = 1;
  double best_time = 1e300;
  for (int strips = 1; strips <= n / 2; ++strips) {
    double half[2][2] = {{0, 0}, {0, 0}};  // [phase][thread]
    for (int k = 0; k < strips; ++k) {
      const int thread = 2 * k < strips ? 0 : 1;  // OpenMP's static split of the strips over two threads
      const std::uint32_t lo = bounds(strips, k), hi = bounds(strips, k + 1);
      half[0][thread] += pairs_in(lo, hi - 1);
      half[1][thread] += pairs_in(hi - 1, hi);
    }
    const double time = std::max(half[0][0], half[0][1]) + std::max(half[1][0], half[1][1]);
    if (time <= best_time) {  // ties: more strips (measured slightly faster: shorter sweeps per thread)
      best_time = time;
      best = strips;
    }
  }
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

PairList BuildPairList(const Particles& p, const Domain& d, double skin,
                       const std::vector<KeyedHistory>& live) {
  PairList list;
  BuildPairList(p, d, skin, live, list);
  return list;
}

void BuildPairList(const Particles& p, const Domain& d, double skin, const std::vector<KeyedHistory>& live,
                   PairList& list, int team) {
  const Grid g = BuildGrid(p, d, skin);
  const std::size_t np = p.size();
  Vec3 shifts[27];
  ImageShifts(d, shifts);
  // live_start[i]: the live histories of particle i as first index are live[live_start[i] .. [i+1]).
  std::vector<std::uint32_t> live_start(np + 1, 0);
  for (const KeyedHistory& h : live) ++live_start[h.i + 1];
  for (std::size_t i = 0; i < np; ++i) live_start[i + 1] += live_start[i];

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

  std::size_t total = 0;
  for (const ChunkPairs& c : chunks) total += c.j.size();
  list.first.resize(total);
  list.second.resize(total);
  list.image.resize(total);
  list.history.resize(total);
  std::size_t k = 0, i = 0;
  for (const ChunkPairs& c : chunks) {
    std::size_t s = 0;
    for (std::uint32_t cnt : c.count) {
      // Histories of i's candidates: a merge with i's live histories (both sorted by j).
      std::uint32_t h = live_start[i];
      for (std::uint32_t q = 0; q < cnt; ++q, ++s, ++k) {
        const std::uint32_t j = c.j[s];
        list.first[k] = static_cast<std::uint32_t>(i);
        list.second[k] = j;
        list.image[k] = c.image[s];
        while (h < live_start[i + 1] && live[h].j < j) ++h;
        list.history[k] = h < live_start[i + 1] && live[h].j == j ? live[h].history : ContactHistory{};
      }
      ++i;
    }
  }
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

void RemapHistories(std::vector<KeyedHistory>& h, const std::vector<std::uint32_t>& new_index_of_old) {
  for (KeyedHistory& e : h) {
    e.i = new_index_of_old[e.i];
    e.j = new_index_of_old[e.j];
    if (e.i > e.j) {
      std::swap(e.i, e.j);
      e.history.xi = -e.history.xi;
    }
  }
  std::sort(h.begin(), h.end(), [](const KeyedHistory& a, const KeyedHistory& b) {
    return a.i != b.i ? a.i < b.i : a.j < b.j;
  });
}

}  // namespace agglofit::engine
