#pragma once
// Touching pairs evaluated kLanes at a time (lanes.h). The force loop collects the touching pairs of a
// slab in its order, the law evaluates them side by side, and their forces are then added one pair at
// a time in that same order: each particle's force and torque take the same terms in the same order
// as from one pair at a time, so the sums have the same bits.
#include <cstdint>
#include <cstring>

#include "agglofit/engine/lanes.h"
#include "agglofit/engine/neighbour_list.h"
#include "agglofit/engine/particles.h"
#include "pair_geometry.h"

namespace agglofit::engine::detail {

// The touching pairs of a slab, as the lanes take them, and the separated ones, whose histories are
// erased.
struct ContactBatch {
  int count = 0;
  std::uint32_t k[kLanes], i[kLanes], j[kLanes];
  alignas(64) double d[3][kLanes];
  alignas(64) double dist2[kLanes], ri[kLanes], rj[kLanes];
  // Room for enough separated pairs that the touching ones, not these, fill the batch.
  static constexpr int kSeparatedMax = 8 * kLanes;
  int separated_count = 0;
  std::uint32_t separated[kSeparatedMax];

  bool Full() const { return count == kLanes || separated_count == kSeparatedMax; }
  // Adds a candidate pair: to the batch if touching, else to the separated pairs. Neither branches
  // (which pairs touch is no pattern a branch predictor learns).
  void Add(std::uint32_t pair, std::uint32_t pi, std::uint32_t pj, const Vec3& dij, double dd, double r_i,
           double r_j, bool touching) {
    k[count] = pair;
    i[count] = pi;
    j[count] = pj;
    for (int a = 0; a < 3; ++a) d[a][count] = dij[a];
    dist2[count] = dd;
    ri[count] = r_i;
    rj[count] = r_j;
    separated[separated_count] = pair;
    count += touching;
    separated_count += !touching;
  }
  // The lanes past the count repeat the last pair: they compute what it computes, and write it.
  void Pad() {
    for (int l = count; l < kLanes; ++l) {
      const int s = count - 1;
      k[l] = k[s];
      i[l] = i[s];
      j[l] = j[s];
      for (int a = 0; a < 3; ++a) d[a][l] = d[a][s];
      dist2[l] = dist2[s];
      ri[l] = ri[s];
      rj[l] = rj[s];
    }
  }
  // Empties the batch (once evaluated) and erases the separated pairs' histories.
  void Clear(PairList& list) {
    count = 0;
    for (int s = 0; s < separated_count; ++s) {
      ContactHistory& h = list.history[separated[s]];
      if (IsLive(h)) h = ContactHistory{};
    }
    separated_count = 0;
  }
};

// Each particle's force and torque over the pairs of a slab: i's (pairs of one i are consecutive)
// stay in registers over its run, j's are added in place.
struct SlabAccumulator {
  static constexpr std::uint32_t kNoRun = 0xffffffffu;
  Particles& p;
  std::uint32_t run_i = kNoRun;
  Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();

  void Add(std::uint32_t i, std::uint32_t j, const Vec3& force_on_j, const Vec3& torque_i, const Vec3& torque_j) {
    if (i != run_i) {
      Flush();
      run_i = i;
      fi = p.f(i);
      ti = p.t(i);
    }
    fi -= force_on_j;
    ti += torque_i;
    p.f(j) += force_on_j;
    p.t(j) += torque_j;
  }
  void Flush() {
    if (run_i == kNoRun) return;
    p.f(run_i) = fi;
    p.t(run_i) = ti;
  }
};


// Evaluates the batch's pairs with `law` and adds their forces through `acc` in the batch's order. Names
// the smaller sphere of a pair overlapping by more than max_overlap_fraction of its radius in `bad`
// (the lowest index).
template <class Law>
void EvaluateContactBatch(const Law& law, Particles& p, PairList& list, ContactBatch& b, double dt,
                          double max_overlap_fraction, SlabAccumulator& acc, std::uint32_t& bad) {
  static_assert(kLanes == 8, "one Motion record or two histories per vector");
  static_assert(sizeof(Motion) == 8 * sizeof(double) && sizeof(ContactHistory) == 4 * sizeof(double));
  b.Pad();
  // Each lane's two motion records (velocity, 1/m, spin, 1/I) and its history (delta_n0, xi), as
  // vectors of the lanes.
  Lanes mi[8], mj[8], h[4];
  for (int l = 0; l < kLanes; ++l) {
    std::memcpy(&mi[l], &p.motion[b.i[l]], sizeof(Lanes));
    std::memcpy(&mj[l], &p.motion[b.j[l]], sizeof(Lanes));
    std::memcpy(reinterpret_cast<double*>(&h[l % 4]) + 4 * (l / 4), &list.history[b.k[l]], sizeof(ContactHistory));
  }
  Transpose8x8(mi);
  Transpose8x8(mj);
  Transpose4x4Halves(h);
  const Lanes ri = LoadLanes(b.ri), rj = LoadLanes(b.rj);
  const LaneContactGeometry g =
      PairGeometryOf(LoadLanes(b.d), Sqrt(LoadLanes(b.dist2)), ri, rj, LaneVec3{mi[0], mi[1], mi[2]}, LaneVec3{mj[0], mj[1], mj[2]},
                     LaneVec3{mi[4], mi[5], mi[6]}, LaneVec3{mj[4], mj[5], mj[6]}, mi[3], mj[3], mi[7], mj[7], dt);
  LaneContactHistory hl{h[0], {h[1], h[2], h[3]}};
  const LaneContactResult c = law.Evaluate(g, hl);

  // Histories back, every lane (a repeated lane writes its pair's own result again).
  h[0] = hl.delta_n0;
  h[1] = hl.xi.x;
  h[2] = hl.xi.y;
  h[3] = hl.xi.z;
  Transpose4x4Halves(h);
  for (int l = 0; l < kLanes; ++l)
    std::memcpy(static_cast<void*>(&list.history[b.k[l]]), reinterpret_cast<const double*>(&h[l % 4]) + 4 * (l / 4), sizeof(ContactHistory));

  const LaneMask deep = g.delta > max_overlap_fraction * Select(ri < rj, ri, rj);
  if (Any(deep))
    for (int l = 0; l < b.count; ++l)
      if (deep[l]) bad = std::min(bad, b.ri[l] <= b.rj[l] ? b.i[l] : b.j[l]);  // name the smaller
  // Forces and torques as eight-double rows per lane (the last field apart), added in order.
  Lanes rows[8] = {c.force_on_j.x, c.force_on_j.y, c.force_on_j.z, c.torque_i.x,
                   c.torque_i.y,   c.torque_i.z,   c.torque_j.x,   c.torque_j.y};
  Transpose8x8(rows);
  const Lanes tjz = c.torque_j.z;
  for (int l = 0; l < b.count; ++l) {
    const Lanes& r = rows[l];
    acc.Add(b.i[l], b.j[l], Vec3(r[0], r[1], r[2]), Vec3(r[3], r[4], r[5]), Vec3(r[6], r[7], tjz[l]));
  }
}

}  // namespace agglofit::engine::detail
