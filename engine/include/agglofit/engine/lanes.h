#pragma once
// Lanes: kLanes contacts side by side, one per lane of a GNU vector, so that a contact law written
// once runs on one contact (double, Vec3) or on kLanes of them (Lanes, LaneVec3).
//
// The laws are written with the free functions below (Dot, Cross, Select, Sqrt, ...) and branch only
// through Select, If and When, so both forms evaluate the same expression, lane by lane, in the same order: with
// floating-point contraction off (CMakeLists.txt) a lane's result has the bits of the scalar one.
// A lane whose branch is not taken may compute an infinity or a NaN there (e.g. 1/0); Select drops
// it, and nothing traps on it.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "agglofit/engine/vec.h"

namespace agglofit::engine {

inline constexpr int kLanes = 8;  // 8 doubles: one AVX-512 register

// Whether the force loop evaluates its contacts kLanes at a time (contact_batch.h). Only with
// AVX-512, where a Lanes is one register: narrower builds split each operation, pass Lanes through
// memory between the laws' pieces, and were measured 1.7-2x slower than one contact at a time
// (README "Benchmark"). The build compiles for its own machine by default (AGGLOFIT_NATIVE).
#if defined(__AVX512F__)
#define AGGLOFIT_LANES 1
#else
#define AGGLOFIT_LANES 0
#endif
// Contacts the force loop evaluates at a time in this build (`agglofit bench` prints it).
inline constexpr int kContactLanes = AGGLOFIT_LANES ? kLanes : 1;

typedef double Lanes __attribute__((vector_size(kLanes * sizeof(double))));
typedef std::int64_t LaneMask __attribute__((vector_size(kLanes * sizeof(double))));  // lanes 0 or -1

struct LaneVec3 {
  Lanes x, y, z;
  static LaneVec3 Zero() { return {Lanes{}, Lanes{}, Lanes{}}; }
};

inline LaneVec3 operator+(const LaneVec3& a, const LaneVec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline LaneVec3 operator-(const LaneVec3& a, const LaneVec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline LaneVec3 operator-(const LaneVec3& a) { return {-a.x, -a.y, -a.z}; }
inline LaneVec3 operator*(const Lanes& s, const LaneVec3& a) { return {s * a.x, s * a.y, s * a.z}; }
inline LaneVec3 operator*(const LaneVec3& a, const Lanes& s) { return {a.x * s, a.y * s, a.z * s}; }
inline LaneVec3 operator*(double s, const LaneVec3& a) { return {s * a.x, s * a.y, s * a.z}; }
inline LaneVec3 operator*(const LaneVec3& a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline LaneVec3 operator/(const LaneVec3& a, const Lanes& s) { return {a.x / s, a.y / s, a.z / s}; }
inline LaneVec3 operator/(const LaneVec3& a, double s) { return {a.x / s, a.y / s, a.z / s}; }
inline LaneVec3& operator+=(LaneVec3& a, const LaneVec3& b) { return a = a + b; }
inline LaneVec3& operator-=(LaneVec3& a, const LaneVec3& b) { return a = a - b; }

// --- one vocabulary for both forms ------------------------------------------------------------------
// Reductions in Eigen's order for a 3-vector, ((x + y) + z); Cross as Eigen's cross().
AGGLOFIT_KERNEL double Dot(const Vec3& a, const Vec3& b) { return a.dot(b); }
AGGLOFIT_KERNEL double SquaredNorm(const Vec3& a) { return a.squaredNorm(); }
AGGLOFIT_KERNEL Vec3 Cross(const Vec3& a, const Vec3& b) { return a.cross(b); }
AGGLOFIT_KERNEL Lanes Dot(const LaneVec3& a, const LaneVec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
AGGLOFIT_KERNEL Lanes SquaredNorm(const LaneVec3& a) { return Dot(a, a); }
AGGLOFIT_KERNEL LaneVec3 Cross(const LaneVec3& a, const LaneVec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

AGGLOFIT_KERNEL double Select(bool c, double a, double b) { return c ? a : b; }
AGGLOFIT_KERNEL Vec3 Select(bool c, const Vec3& a, const Vec3& b) { return c ? a : b; }
AGGLOFIT_KERNEL Lanes Select(LaneMask c, Lanes a, Lanes b) {
  LaneMask ia, ib;
  std::memcpy(&ia, &a, sizeof a);
  std::memcpy(&ib, &b, sizeof b);
  const LaneMask r = (c & ia) | (~c & ib);
  Lanes out;
  std::memcpy(&out, &r, sizeof out);
  return out;
}
AGGLOFIT_KERNEL LaneVec3 Select(LaneMask c, const LaneVec3& a, const LaneVec3& b) {
  return {Select(c, a.x, b.x), Select(c, a.y, b.y), Select(c, a.z, b.z)};
}

AGGLOFIT_KERNEL bool And(bool a, bool b) { return a && b; }
AGGLOFIT_KERNEL bool Or(bool a, bool b) { return a || b; }
AGGLOFIT_KERNEL bool Not(bool a) { return !a; }
AGGLOFIT_KERNEL LaneMask And(LaneMask a, LaneMask b) { return a & b; }
AGGLOFIT_KERNEL LaneMask Or(LaneMask a, LaneMask b) { return a | b; }
AGGLOFIT_KERNEL LaneMask Not(LaneMask a) { return ~a; }

AGGLOFIT_KERNEL double Sqrt(double a) { return std::sqrt(a); }
AGGLOFIT_KERNEL double Abs(double a) { return std::abs(a); }
AGGLOFIT_KERNEL double Max(double a, double b) { return std::max(a, b); }
AGGLOFIT_KERNEL Lanes Sqrt(Lanes a) {
  Lanes r;
  for (int l = 0; l < kLanes; ++l) r[l] = std::sqrt(a[l]);
  return r;
}
AGGLOFIT_KERNEL Lanes Abs(Lanes a) {
  Lanes r;
  for (int l = 0; l < kLanes; ++l) r[l] = std::abs(a[l]);
  return r;
}
// std::max(a, b) is (a < b) ? b : a; so is this, lane by lane (the same result for a NaN or a signed zero).
AGGLOFIT_KERNEL Lanes Max(Lanes a, Lanes b) { return Select(a < b, b, a); }

// kLanes doubles from memory, and back.
AGGLOFIT_KERNEL Lanes LoadLanes(const double* a) {
  Lanes v;
  std::memcpy(&v, a, sizeof v);
  return v;
}
AGGLOFIT_KERNEL LaneVec3 LoadLanes(const double (&a)[3][kLanes]) { return {LoadLanes(a[0]), LoadLanes(a[1]), LoadLanes(a[2])}; }

// Eight records of eight doubles, one per lane (row l: lane l's record), as the record's eight
// fields across the lanes (column f: field f of every lane), in place. Three rounds of shuffles.
AGGLOFIT_KERNEL void Transpose8x8(Lanes (&m)[8]) {
  static_assert(kLanes == 8, "Transpose8x8 is for eight lanes");
  Lanes t[8], u[8];
  for (int a = 0; a < 8; a += 2) {
    t[a] = __builtin_shufflevector(m[a], m[a + 1], 0, 8, 2, 10, 4, 12, 6, 14);
    t[a + 1] = __builtin_shufflevector(m[a], m[a + 1], 1, 9, 3, 11, 5, 13, 7, 15);
  }
  for (int a = 0; a < 8; a += 4)
    for (int b = 0; b < 2; ++b) {
      u[a + b] = __builtin_shufflevector(t[a + b], t[a + b + 2], 0, 1, 8, 9, 4, 5, 12, 13);
      u[a + b + 2] = __builtin_shufflevector(t[a + b], t[a + b + 2], 2, 3, 10, 11, 6, 7, 14, 15);
    }
  for (int b = 0; b < 4; ++b) {
    m[b] = __builtin_shufflevector(u[b], u[b + 4], 0, 1, 2, 3, 8, 9, 10, 11);
    m[b + 4] = __builtin_shufflevector(u[b], u[b + 4], 4, 5, 6, 7, 12, 13, 14, 15);
  }
}

// Eight records of four doubles as their four fields across the lanes, and back: m[l] holds record l
// in its low half and record l + 4 in its high half, and each half is transposed as a 4 x 4 block
// (its own inverse).
AGGLOFIT_KERNEL void Transpose4x4Halves(Lanes (&m)[4]) {
  const Lanes t0 = __builtin_shufflevector(m[0], m[1], 0, 8, 2, 10, 4, 12, 6, 14);
  const Lanes t1 = __builtin_shufflevector(m[0], m[1], 1, 9, 3, 11, 5, 13, 7, 15);
  const Lanes t2 = __builtin_shufflevector(m[2], m[3], 0, 8, 2, 10, 4, 12, 6, 14);
  const Lanes t3 = __builtin_shufflevector(m[2], m[3], 1, 9, 3, 11, 5, 13, 7, 15);
  m[0] = __builtin_shufflevector(t0, t2, 0, 1, 8, 9, 4, 5, 12, 13);
  m[1] = __builtin_shufflevector(t1, t3, 0, 1, 8, 9, 4, 5, 12, 13);
  m[2] = __builtin_shufflevector(t0, t2, 2, 3, 10, 11, 6, 7, 14, 15);
  m[3] = __builtin_shufflevector(t1, t3, 2, 3, 10, 11, 6, 7, 14, 15);
}

// A constant in the form S: Splat<double>(1.0), Splat<Lanes>(1.0).
template <class S>
AGGLOFIT_KERNEL S Splat(double s) { return s; }
template <>
AGGLOFIT_KERNEL Lanes Splat<Lanes>(double s) { return Lanes{} + s; }

AGGLOFIT_KERNEL bool Any(bool c) { return c; }
AGGLOFIT_KERNEL bool Any(LaneMask c) {
  std::int64_t any = 0;
  for (int l = 0; l < kLanes; ++l) any |= c[l];
  return any != 0;
}
AGGLOFIT_KERNEL bool All(bool c) { return c; }
AGGLOFIT_KERNEL bool All(LaneMask c) {
  std::int64_t all = -1;
  for (int l = 0; l < kLanes; ++l) all &= c[l];
  return all != 0;
}

// Select(c, a(), b()), evaluating only the side some lane takes: one contact branches, as a scalar
// law would; kLanes contacts skip a costly side (a slip, a rescaling) when no lane needs it.
template <class M, class A, class B>
AGGLOFIT_KERNEL auto If(M c, A&& a, B&& b) -> decltype(a()) {
  if (All(c)) return a();
  if (!Any(c)) return b();
  return Select(c, a(), b());
}
// a() where c holds, otherwise `otherwise`.
template <class M, class A, class T>
AGGLOFIT_KERNEL T When(M c, A&& a, const T& otherwise) {
  return If(c, a, [&] { return otherwise; });
}

// Removes the component of `v` along the unit vector `n` and restores its former length, so a stored
// tangential quantity (spring elongation, bond shear force) follows the rotation of the contact plane
// without gaining or losing magnitude. When the removed part is below 1e-8 of |v| the length changes
// by less than one rounding unit and the rescaling is skipped (the common case of a slowly turning
// contact, and bit-identical to rescaling there).
template <class V>
AGGLOFIT_KERNEL void RotateIntoPlane(V& v, const V& n) {
  const auto vn = Dot(v, n);
  v = When(
      Not(vn == 0.0),
      [&] {
        const auto old_norm2 = SquaredNorm(v);
        const V cut = v - vn * n;
        const auto new_norm2 = SquaredNorm(cut);
        return When(And(Not(vn * vn <= 1e-16 * old_norm2), new_norm2 > 0.0),
                    [&] { return V(cut * Sqrt(old_norm2 / new_norm2)); }, cut);
      },
      v);
}

}  // namespace agglofit::engine
