#pragma once
// Touching pairs evaluated kLanes at a time (lanes.h). The force loop collects the touching pairs of a
// slab in its order, the law evaluates them side by side, and their forces are then added one pair at
// a time in that same order: each particle's force and torque take the same terms in the same order
// as from one pair at a time, so the sums have the same bits.
#include <algorithm>
#include <cstdint>
#include <cstring>
#if defined(__AVX512F__)
#include <immintrin.h>
#endif

#include "agglofit/engine/lanes.h"
#include "agglofit/engine/neighbour_list.h"
#include "agglofit/engine/particles.h"
#include "pair_geometry.h"

namespace agglofit::engine::detail {

// One candidate pair's separation and radii, and whether the spheres touch, as the force loop tests it.
struct Candidate {
  std::uint32_t k, i, j;
  Vec3 d;  // x_j (periodic image) - x_i
  double ri, rj, dist2;
  bool touching;
};
inline Candidate CandidateOf(const PairList& list, const Particles& p, const Vec3* shifts, std::uint32_t k) {
  Candidate c;
  c.k = k;
  c.i = list.first[k];
  c.j = list.second[k];
  c.d = p.x(c.j) + shifts[list.image[k]] - p.x(c.i);
  c.ri = p.r(c.i);
  c.rj = p.r(c.j);
  const double rs = c.ri + c.rj;
  c.dist2 = c.d.squaredNorm();
  c.touching = c.dist2 < rs * rs;
  return c;
}

// The touching pairs of a slab, as the lanes take them, and the separated ones, whose histories are
// erased. Candidates come in one at a time (Add) or eight at a time (AddEight); the touching ones
// queue in the slab's order, and the first kLanes of them are evaluated once there are that many.
struct ContactBatch {
  static constexpr int kRoom = 2 * kLanes;  // a full batch plus one AddEight's worth
  int count = 0;
  alignas(32) std::uint32_t k[kRoom], i[kRoom], j[kRoom];
  alignas(64) double d[3][kRoom];
  alignas(64) double dist2[kRoom], ri[kRoom], rj[kRoom];
  // Room for enough separated pairs that the touching ones, not these, fill the batch.
  static constexpr int kSeparatedMax = 8 * kLanes;
  int separated_count = 0;
  alignas(32) std::uint32_t separated[kSeparatedMax + kLanes];

  bool Ready() const { return count >= kLanes; }
  bool SeparatedFull() const { return separated_count > kSeparatedMax - kLanes; }
  // Adds a candidate pair: to the batch if touching, else to the separated pairs. Neither branches
  // (which pairs touch is no pattern a branch predictor learns).
  void Add(const Candidate& c) {
    k[count] = c.k;
    i[count] = c.i;
    j[count] = c.j;
    for (int a = 0; a < 3; ++a) d[a][count] = c.d[a];
    dist2[count] = c.dist2;
    ri[count] = c.ri;
    rj[count] = c.rj;
    separated[separated_count] = c.k;
    count += c.touching;
    separated_count += !c.touching;
  }
#if AGGLOFIT_LANES
  // GCC 12's casts between vector widths warn of an undefined upper half; GNU shuffles do not.
  typedef double Quad __attribute__((vector_size(4 * sizeof(double))));
  typedef std::int32_t Index8 __attribute__((vector_size(8 * sizeof(std::int32_t))));
  typedef std::int32_t Index16 __attribute__((vector_size(16 * sizeof(std::int32_t))));
  // Adds the candidates pairs[0..kLanes): their distance tests side by side (the scalar loop's
  // expressions, lane by lane), the touching ones compressed into the batch in their order.
  void AddEight(const std::uint32_t* pairs, const PairList& list, const Particles& p, const Vec3* shifts) {
    static_assert(sizeof(Placement) == 4 * sizeof(double) && sizeof(Vec3) == 3 * sizeof(double));
    const __m256i kv = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(pairs));
    // Gathers are slow on some cores; a slab's candidates mostly are consecutive list entries, and
    // their records are loaded whole.
    __m256i iv, jv;
    const __m256i run = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(pairs[0])), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
    if (_mm256_cmpeq_epi32_mask(kv, run) == 0xff) {
      iv = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(list.first.data() + pairs[0]));
      jv = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(list.second.data() + pairs[0]));
    } else {
      iv = _mm256_i32gather_epi32(reinterpret_cast<const int*>(list.first.data()), kv, 4);
      jv = _mm256_i32gather_epi32(reinterpret_cast<const int*>(list.second.data()), kv, 4);
    }
    alignas(32) std::uint32_t ia[kLanes], ja[kLanes];
    _mm256_store_si256(reinterpret_cast<__m256i*>(ia), iv);
    _mm256_store_si256(reinterpret_cast<__m256i*>(ja), jv);
    // Both spheres' placements (x, y, z, r) as four fields across the lanes.
    Lanes xi[4], xj[4];
    const auto record = [&](std::uint32_t a, std::uint32_t b) {
      Quad lo, hi;
      std::memcpy(&lo, &p.place[a], sizeof lo);
      std::memcpy(&hi, &p.place[b], sizeof hi);
      return Lanes(__builtin_shufflevector(lo, hi, 0, 1, 2, 3, 4, 5, 6, 7));
    };
    for (int l = 0; l < 4; ++l) {
      xi[l] = record(ia[l], ia[l + 4]);
      xj[l] = record(ja[l], ja[l + 4]);
    }
    Transpose4x4Halves(xi);
    Transpose4x4Halves(xj);
    // The periodic image's shift: one for all eight, as a rule.
    LaneVec3 shift;
    std::uint8_t image[kLanes];
    for (int l = 0; l < kLanes; ++l) image[l] = list.image[pairs[l]];
    if (std::all_of(image + 1, image + kLanes, [&](std::uint8_t m) { return m == image[0]; })) {
      const Vec3& s = shifts[image[0]];
      shift = {Splat<Lanes>(s.x()), Splat<Lanes>(s.y()), Splat<Lanes>(s.z())};
    } else {
      for (int l = 0; l < kLanes; ++l) {
        const Vec3& s = shifts[image[l]];
        shift.x[l] = s.x();
        shift.y[l] = s.y();
        shift.z[l] = s.z();
      }
    }
    const LaneVec3 dv{(xj[0] + shift.x) - xi[0], (xj[1] + shift.y) - xi[1], (xj[2] + shift.z) - xi[2]};
    const Lanes rv_i = xi[3], rv_j = xj[3];
    const Lanes rs = rv_i + rv_j;
    const Lanes dd = SquaredNorm(dv);
    const __mmask8 touching = _mm512_cmp_pd_mask(__m512d(dd), __m512d(rs * rs), _CMP_LT_OQ);
    const __mmask8 apart = static_cast<__mmask8>(~touching);
    // Compressed in registers and stored whole (the arrays have the room): a compressing store to
    // memory is microcoded on some cores.
    const auto put = [&](double* dst, Lanes v) { _mm512_storeu_pd(dst, _mm512_maskz_compress_pd(touching, __m512d(v))); };
    const auto put_index = [](std::uint32_t* dst, __m256i v, __mmask8 m) {
      const Index16 wide = __builtin_shufflevector(Index8(v), Index8{}, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
      const Index16 packed = Index16(_mm512_maskz_compress_epi32(m, __m512i(wide)));
      const Index8 low = __builtin_shufflevector(packed, packed, 0, 1, 2, 3, 4, 5, 6, 7);
      std::memcpy(dst, &low, sizeof low);
    };
    put_index(k + count, kv, touching);
    put_index(i + count, iv, touching);
    put_index(j + count, jv, touching);
    put(d[0] + count, dv.x);
    put(d[1] + count, dv.y);
    put(d[2] + count, dv.z);
    put(dist2 + count, dd);
    put(ri + count, rv_i);
    put(rj + count, rv_j);
    put_index(separated + separated_count, kv, apart);
    const int n = __builtin_popcount(touching);
    count += n;
    separated_count += kLanes - n;
  }
#endif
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
  // Drops the first kLanes pairs (evaluated), moving the queue's rest to the front.
  void DropEvaluated() {
    // Moves all kLanes of the back half (a fixed size, inlined); those past the rest are not read.
    const auto move = [](auto* a) { std::memcpy(a, a + kLanes, sizeof(*a) * kLanes); };
    move(k);
    move(i);
    move(j);
    for (auto& c : d) move(c);
    move(dist2);
    move(ri);
    move(rj);
    count -= kLanes;
  }
  // Forgets the separated pairs (for a pass that writes no history).
  void ForgetSeparated() { separated_count = 0; }
  // Erases the separated pairs' histories.
  void EraseSeparated(PairList& list) {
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

// The law on the batch's first kLanes pairs (the batch padded when it has fewer), each from its
// history, writing nothing back: the lanes' geometry, their histories as the law leaves them, and
// the result.
struct LaneEvaluation {
  LaneContactGeometry g;
  LaneContactHistory h;
  LaneContactResult c;
};
template <class Law>
AGGLOFIT_KERNEL LaneEvaluation EvaluateLanes(const Law& law, const Particles& p, const PairList& list, ContactBatch& b, double dt) {
  static_assert(kLanes == 8, "one Motion record or two histories per vector");
  static_assert(sizeof(Motion) == 8 * sizeof(double) && sizeof(ContactHistory) == 4 * sizeof(double));
  if (b.count < kLanes) b.Pad();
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
  const LaneVec3 d{LoadLanes(b.d[0]), LoadLanes(b.d[1]), LoadLanes(b.d[2])};
  // Built in the returned object (a copy of its 576 bytes showed in the force loop's profile).
  LaneEvaluation e{PairGeometryOf(d, Sqrt(LoadLanes(b.dist2)), ri, rj, LaneVec3{mi[0], mi[1], mi[2]},
                                  LaneVec3{mj[0], mj[1], mj[2]}, LaneVec3{mi[4], mi[5], mi[6]}, LaneVec3{mj[4], mj[5], mj[6]},
                                  mi[3], mj[3], mi[7], mj[7], dt),
                   LaneContactHistory{h[0], {h[1], h[2], h[3]}},
                   {}};
  e.c = law.Evaluate(e.g, e.h);
  return e;
}

// Evaluates the batch's first kLanes pairs (or all, if fewer) with `law`, writes their histories and
// adds their forces through `acc` in the batch's order. Names the smaller sphere of a pair
// overlapping by more than max_overlap_fraction of its radius in `bad` (the lowest index).
template <class Law>
void EvaluateContactBatch(const Law& law, Particles& p, PairList& list, ContactBatch& b, double dt,
                          double max_overlap_fraction, SlabAccumulator& acc, std::uint32_t& bad) {
  const int n = std::min(b.count, kLanes);
  const LaneEvaluation e = EvaluateLanes(law, p, list, b, dt);
  const LaneContactGeometry& g = e.g;
  const LaneContactHistory& hl = e.h;
  const LaneContactResult& c = e.c;
  const Lanes ri = LoadLanes(b.ri), rj = LoadLanes(b.rj);
  Lanes h[4];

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
    for (int l = 0; l < n; ++l)
      if (deep[l]) bad = std::min(bad, b.ri[l] <= b.rj[l] ? b.i[l] : b.j[l]);  // name the smaller
  // Forces and torques as eight-double rows per lane (the last field apart), added in order.
  Lanes rows[8] = {c.force_on_j.x, c.force_on_j.y, c.force_on_j.z, c.torque_i.x,
                   c.torque_i.y,   c.torque_i.z,   c.torque_j.x,   c.torque_j.y};
  Transpose8x8(rows);
  const Lanes tjz = c.torque_j.z;
  for (int l = 0; l < n; ++l) {
    const Lanes& r = rows[l];
    acc.Add(b.i[l], b.j[l], Vec3(r[0], r[1], r[2]), Vec3(r[3], r[4], r[5]), Vec3(r[6], r[7], tjz[l]));
  }
}

}  // namespace agglofit::engine::detail
