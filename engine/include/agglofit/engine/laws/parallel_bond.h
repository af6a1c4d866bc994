#pragma once
// Parallel bond of Potyondy and Cundall (2004), paper Eq. (9)-(11).
//
// A cylinder of cement of radius rb between two particles carries, incrementally from zero at creation,
//   dF_n = -v_n kn_b A dt,   dF_t = -v_t kt_b A dt,   dM_n = -w_n kt_b J dt,   dM_t = -w_t kn_b (J/2) dt
// with A = pi rb^2, J = pi rb^4 / 2, kn_b = E_b / (ri + rj) (Eq. 10) and kt_b = shear_ratio kn_b;
// v and w are the velocity of j's contact point and the spin of j, both relative to i. The shear force
// and the bending moment are vectors kept in the bond plane as the bond rotates. The bond breaks when
//   sigma_max = -F_n/A + 2 |M_t| rb / J > sigma_c   (tension)  or
//   tau_max   =  |F_t|/A +  |M_n| rb / J > tau_c     (shear)    (Eq. 11; tension is tested first).
// F_n > 0 is compression, like the contact force. Parameters [Pa]: E_b, sigma_c, tau_c; shear_ratio [-].
// A bond's damage d (0 in the paper's model) lowers the strength it resists to (1 - d) sigma_c and
// (1 - d) tau_c; only an extension sets it (effects/bond_hooks.h, e.g. displacement softening).
#include <cmath>

#include "agglofit/engine/laws/contact_geometry.h"

namespace agglofit::engine {

enum class BondBreak : std::uint8_t { kNone = 0, kTension = 1, kShear = 2 };

template <class S>
struct BasicParallelBondStrength {
  S sigma_c;  // tensile strength [Pa]
  S tau_c;    // shear strength [Pa]
};
using ParallelBondStrength = BasicParallelBondStrength<double>;

// The bond's cross-section A = pi rb^2 and polar moment J = pi rb^4 / 2, for one bond or kLanes.
template <class B>
AGGLOFIT_KERNEL auto BondArea(const B& b) { return kPi * b.rb * b.rb; }
template <class B>
AGGLOFIT_KERNEL auto BondPolarMoment(const B& b) { return 0.5 * kPi * b.rb * b.rb * b.rb * b.rb; }
// The strength the bond resists now; sigma_c and tau_c stay the strengths of the intact bond.
template <class B>
AGGLOFIT_KERNEL auto BondStrengthNow(const B& b) {
  using S = decltype(b.rb);
  return BasicParallelBondStrength<S>{S((1.0 - b.damage) * b.sigma_c), S((1.0 - b.damage) * b.tau_c)};
}

struct ParallelBondState {
  double rb = 0.0;           // bond radius [m]
  double kn_b = 0.0;         // normal stiffness per area E_b / (ri + rj) [Pa/m]
  double kt_b = 0.0;         // shear stiffness per area [Pa/m]
  double sigma_c = 0.0;      // this bond's tensile strength [Pa]
  double tau_c = 0.0;        // this bond's shear strength [Pa]
  double fn = 0.0;           // normal force, > 0 compression [N]
  Vec3 ft = Vec3::Zero();    // shear force on j [N]
  double mn = 0.0;           // twisting moment on j about n [N m]
  Vec3 mt = Vec3::Zero();    // bending moment on j [N m]
  double damage = 0.0;       // fraction of the strength lost [-], 0 = intact (kept last: checkpoint format 4)

  ParallelBondStrength Strength() const { return BondStrengthNow(*this); }
  double Area() const { return BondArea(*this); }
  double PolarMoment() const { return BondPolarMoment(*this); }
};

// kLanes bonds side by side (lanes.h), the fields of ParallelBondState.
struct LaneBondState {
  Lanes rb, kn_b, kt_b, sigma_c, tau_c, fn;
  LaneVec3 ft;
  Lanes mn;
  LaneVec3 mt;
  Lanes damage;
};

struct BondStress {
  double sigma_max;  // [Pa]
  double tau_max;    // [Pa]
};

inline BondStress ParallelBondStresses(const ParallelBondState& b) {
  const double a = b.Area(), j = b.PolarMoment();
  return {-b.fn / a + 2.0 * b.mt.norm() * b.rb / j, b.ft.norm() / a + std::abs(b.mn) * b.rb / j};
}

// Eq. (11) against the strength, multiplied through by the area A = pi rb^2 (2 rb A / J = 4 / rb):
//   tension: 4 |M_t| / rb > sigma_c A + F_n,   shear: |F_t| + 2 |M_n| / rb > tau_c A,
// and by rb, and squared where both sides are positive, so that it takes no square root or division
// (this runs for every bond every step). ParallelBondStresses gives the stresses themselves.
// Returns the BondBreak as a number (0 none, 1 tension, 2 shear), for one bond or kLanes.
template <class S, class B>
AGGLOFIT_KERNEL S BondBreakCode(const BasicParallelBondStrength<S>& strength, const B& b) {
  const S a = BondArea(b);
  const S tension_room = b.rb * (strength.sigma_c * a + b.fn);  // > 4 |M_t| while intact
  const auto tension = Or(tension_room < 0.0, 16.0 * SquaredNorm(b.mt) > tension_room * tension_room);
  const S shear_room = b.rb * strength.tau_c * a - 2.0 * Abs(b.mn);  // > rb |F_t| while intact
  const auto shear = Or(shear_room < 0.0, b.rb * b.rb * SquaredNorm(b.ft) > shear_room * shear_room);
  return Select(tension, Splat<S>(1.0), Select(shear, Splat<S>(2.0), Splat<S>(0.0)));
}
AGGLOFIT_KERNEL BondBreak ParallelBondBreak(const ParallelBondStrength& strength, const ParallelBondState& b) {
  return static_cast<BondBreak>(static_cast<int>(BondBreakCode(strength, b)));
}

// The force on j and the torques that the bond's current loads exert.
template <class S, class V, class B>
AGGLOFIT_KERNEL void ParallelBondLoads(const V& n, const S& r_i, const S& r_j, const B& b, BasicContactResult<V>& out) {
  const V moment = b.mn * n + b.mt;
  const V nxft = Cross(n, b.ft);
  out.force_on_j = b.fn * n + b.ft;
  out.torque_i = -r_i * nxft - moment;
  out.torque_j = -r_j * nxft + moment;
}

// Advances the bond's loads by one step (w_ji = w_j - w_i) and returns its break code (BondBreakCode);
// the loads it then exerts are ParallelBondLoads.
template <class S, class V, class B>
AGGLOFIT_KERNEL S AdvanceParallelBond(const BasicParallelBondStrength<S>& strength, const V& n, const V& v_rel,
                                      const V& w_ji, double dt, B& b) {
  RotateIntoPlane(b.ft, n);
  RotateIntoPlane(b.mt, n);
  const S a = BondArea(b), j = BondPolarMoment(b);
  const S vn = Dot(v_rel, n);
  const V vt = v_rel - vn * n;
  const S wn = Dot(w_ji, n);
  const V wt = w_ji - wn * n;
  b.fn -= vn * b.kn_b * a * dt;
  b.ft -= vt * S(b.kt_b * a * dt);
  b.mn -= wn * b.kt_b * j * dt;
  b.mt -= wt * S(b.kn_b * 0.5 * j * dt);
  return BondBreakCode(strength, b);
}

// Advances the bond by one step. w_ji = w_j - w_i. Returns the break, if any; a broken bond exerts
// nothing in this step. Otherwise writes its force and torques into out.
AGGLOFIT_KERNEL BondBreak UpdateParallelBond(const ParallelBondStrength& strength, const Vec3& n, const Vec3& v_rel,
                                    const Vec3& w_ji, double r_i, double r_j, double dt,
                                    ParallelBondState& b, ContactResult& out) {
  const auto brk = static_cast<BondBreak>(static_cast<int>(AdvanceParallelBond(strength, n, v_rel, w_ji, dt, b)));
  if (brk != BondBreak::kNone) return brk;
  ParallelBondLoads(n, r_i, r_j, b, out);
  return BondBreak::kNone;
}

}  // namespace agglofit::engine
