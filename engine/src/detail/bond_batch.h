#pragma once
// Intact bonds advanced kLanes at a time (lanes.h), for the bond pass without extensions. The pass
// collects each particle's bonds in its order; the parallel-bond law advances them side by side; each
// bond's break, its loads on i and its stored j side are then applied one bond at a time in that
// same order, so every sum takes the same terms in the same order as one bond at a time.
#include <cstdint>
#include <cstring>

#include "agglofit/engine/bonds.h"
#include "agglofit/engine/lanes.h"
#include "agglofit/engine/particles.h"

namespace agglofit::engine::detail {

struct BondBatch {
  int count = 0;
  std::uint32_t k[kLanes], i[kLanes], j[kLanes];

  bool Full() const { return count == kLanes; }
  void Add(std::uint32_t bond, std::uint32_t pi, std::uint32_t pj) {
    k[count] = bond;
    i[count] = pi;
    j[count] = pj;
    ++count;
  }
  // The lanes past the count repeat the last bond: they compute what it computes, and write it.
  void Pad() {
    for (int l = count; l < kLanes; ++l) k[l] = k[count - 1], i[l] = i[count - 1], j[l] = j[count - 1];
  }
};

// A particle's sum over its bonds, from zero, added to its force and torque once its bonds are done.
struct BondAccumulator {
  static constexpr std::uint32_t kNoRun = 0xffffffffu;
  Particles& p;
  std::uint32_t run_i = kNoRun;
  Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();

  // Starts i's sum if it is not the one running (a particle whose bonds all break still adds its zero).
  void Touch(std::uint32_t i) {
    if (i == run_i) return;
    Flush();
    run_i = i;
    fi.setZero();
    ti.setZero();
  }
  void Add(std::uint32_t i, const Vec3& force_on_j, const Vec3& torque_i) {
    Touch(i);
    fi -= force_on_j;
    ti += torque_i;
  }
  void Flush() {
    if (run_i == kNoRun) return;
    p.f(run_i) += fi;
    p.t(run_i) += ti;
    run_i = kNoRun;
  }
};

// Advances the batch's bonds, applies their breaks and adds their loads on i through `acc`, in order.
// Returns the bonds that broke.
inline std::size_t AdvanceBondBatch(const Particles& p, Bonds& b, BondBatch& batch, const Vec3* shifts, double dt,
                                    BondAccumulator& acc) {
  static_assert(kLanes == 8 && sizeof(ParallelBondState) == 14 * sizeof(double), "a bond record is 8 + 6 doubles");
  static_assert(sizeof(Placement) == 4 * sizeof(double) && sizeof(Motion) == 8 * sizeof(double));
  batch.Pad();
  Lanes s0[8], s1[8] = {}, mi[8], mj[8], xi[4], xj[4];
  alignas(64) double shift[3][kLanes];
  for (int l = 0; l < kLanes; ++l) {
    const double* rec = reinterpret_cast<const double*>(&b.state[batch.k[l]]);
    std::memcpy(&s0[l], rec, 8 * sizeof(double));
    std::memcpy(&s1[l], rec + 8, 6 * sizeof(double));
    std::memcpy(&mi[l], &p.motion[batch.i[l]], sizeof(Lanes));
    std::memcpy(&mj[l], &p.motion[batch.j[l]], sizeof(Lanes));
    std::memcpy(reinterpret_cast<double*>(&xi[l % 4]) + 4 * (l / 4), &p.place[batch.i[l]], sizeof(Placement));
    std::memcpy(reinterpret_cast<double*>(&xj[l % 4]) + 4 * (l / 4), &p.place[batch.j[l]], sizeof(Placement));
    const Vec3& sh = shifts[b.image[batch.k[l]]];
    for (int a = 0; a < 3; ++a) shift[a][l] = sh[a];
  }
  Transpose8x8(s0);
  Transpose8x8(s1);
  Transpose8x8(mi);
  Transpose8x8(mj);
  Transpose4x4Halves(xi);
  Transpose4x4Halves(xj);
  // As BondNormal and the bond pass one bond at a time: d = (x_j + shift) - x_i, n = d normalised.
  const LaneVec3 d = LaneVec3{xj[0], xj[1], xj[2]} + LoadLanes(shift) - LaneVec3{xi[0], xi[1], xi[2]};
  const Lanes z = SquaredNorm(d);
  const LaneVec3 n = Select(z > 0.0, LaneVec3(d / Sqrt(z)), d);
  const Lanes ri = xi[3], rj = xj[3];
  const LaneVec3 vi{mi[0], mi[1], mi[2]}, wi{mi[4], mi[5], mi[6]};
  const LaneVec3 vj{mj[0], mj[1], mj[2]}, wj{mj[4], mj[5], mj[6]};
  const LaneVec3 v_rel = vj - vi - Cross(LaneVec3(ri * wi + rj * wj), n);
  LaneBondState bs{s0[0], s0[1], s0[2], s0[3], s0[4], s0[5], {s0[6], s0[7], s1[0]}, s1[1], {s1[2], s1[3], s1[4]}, s1[5]};
  const Lanes code = AdvanceParallelBond(BondStrengthNow(bs), n, v_rel, LaneVec3(wj - wi), dt, bs);
  LaneContactResult c;
  ParallelBondLoads(n, ri, rj, bs, c);

  // Records back, every lane (a repeated lane writes its bond's own result again); a broken bond
  // keeps its last loads, as one bond at a time.
  s0[5] = bs.fn;
  s0[6] = bs.ft.x;
  s0[7] = bs.ft.y;
  s1[0] = bs.ft.z;
  s1[1] = bs.mn;
  s1[2] = bs.mt.x;
  s1[3] = bs.mt.y;
  s1[4] = bs.mt.z;
  Transpose8x8(s0);
  Transpose8x8(s1);
  for (int l = 0; l < kLanes; ++l) {
    double* rec = reinterpret_cast<double*>(&b.state[batch.k[l]]);
    std::memcpy(rec, &s0[l], 8 * sizeof(double));
    std::memcpy(rec + 8, &s1[l], 6 * sizeof(double));
  }
  Lanes rows[8] = {c.force_on_j.x, c.force_on_j.y, c.force_on_j.z, c.torque_i.x,
                   c.torque_i.y,   c.torque_i.z,   c.torque_j.x,   c.torque_j.y};
  Transpose8x8(rows);
  const Lanes tjz = c.torque_j.z;
  const bool store_j = !b.force_on_j.empty();
  std::size_t broken = 0;
  for (int l = 0; l < batch.count; ++l) {
    const std::uint32_t k = batch.k[l];
    if (code[l] != 0.0) {
      b.intact[k] = 0;
      b.broke_now[k] = static_cast<std::uint8_t>(code[l]);
      ++broken;
      acc.Touch(batch.i[l]);
      continue;
    }
    const Lanes& r = rows[l];
    const Vec3 f(r[0], r[1], r[2]);
    acc.Add(batch.i[l], f, Vec3(r[3], r[4], r[5]));
    if (store_j) {
      b.force_on_j[k] = f;
      b.torque_j[k] = Vec3(r[6], r[7], tjz[l]);
    }
  }
  batch.count = 0;
  return broken;
}

}  // namespace agglofit::engine::detail
