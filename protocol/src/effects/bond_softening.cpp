// bond_softening: displacement softening of the bonds after their strength.
//
// The paper's bond carries its load elastically up to sigma_c (or tau_c) and then loses it in one
// step. A binder bridge of starch or gluten need not snap like glass: it can yield, neck and tear
// over a finite opening, and quasi-brittle materials are modelled with bonds whose capacity falls
// over a softening displacement after the peak (Ma and Huang 2018, a displacement-softening contact
// model for quasi-brittle materials). Lab tablets of plain and steamed starch are semi-brittle
// (Fig. 9: a round peak and a tail). Here a bond whose stress reaches its strength is kept, and its
// capacity falls linearly (not exponentially: the softening ends at a finite opening, where the
// bond is logged as broken) with the further opening, to zero over the softening displacement u_s =
// softening_ratio x u_p, where u_p is the elastic displacement at the strength (sigma_c / kn_b in
// tension, tau_c / kt_b in shear); then it breaks. In one-dimensional tension its force follows F =
// kn_b A u up to F_c = sigma_c A at u_p, then F_c (1 - (u - u_p) / u_s) to zero at u_p + u_s, and
// it dissipates the fracture energy G = sigma_c^2 (1 + softening_ratio) / (2 kn_b) per area,
// against sigma_c^2 / (2 kn_b) of the sudden break. The state is the bond's damage d
// (checkpointed): the bond resists (1 - d) of its strengths (parallel_bond.h). Each step in which
// the elastic trial stress passes that, with q the larger of sigma_max / sigma_c and tau_max /
// tau_c, the overshoot is opening beyond the peak (return mapping, exact for a monotonic
// one-dimensional opening): the remaining capacity becomes c = ((1 + R)(1 - d) - q) / R with R =
// softening_ratio, every stored load (normal and shear force, twisting and bending moment) is
// scaled by c / q, so the bond carries exactly the softened stress, d = 1 - c, and the bond breaks
// when c <= 0. One factor for all loads and both criteria: the bridge is one damaged cross-section.
// On unloading the loads fall with the intact stiffness (a permanent opening stays, as in
// plasticity) and reloading meets the softened capacity. Signature on the curve (expected): the
// peak is rounder, higher and later (bonds past their strength still carry load while their
// neighbours catch up), the fall after it slower and the tail longer; the initial slope is
// unchanged. softening_ratio -> 0 is the paper's sudden loss. Parameters: softening_ratio [-],
// 0.01-100, default 3. Acts in the diametral stage (the bond law past its strength).
#include <algorithm>

#include "agglofit/protocol/effects/effect.h"

namespace agglofit::protocol::effects {

namespace {

class LinearSoftening final : public engine::BondHooks {
 public:
  explicit LinearSoftening(double ratio) : ratio_(ratio) {}
  bool OnStrengthReached(engine::ParallelBondState& b, engine::BondBreak /*mode*/) const override {
    const engine::BondStress s = engine::ParallelBondStresses(b);
    const double q = std::max(s.sigma_max / b.sigma_c, s.tau_max / b.tau_c);  // trial stress / strength
    const double c = ((1.0 + ratio_) * (1.0 - b.damage) - q) / ratio_;       // capacity left
    if (c <= 0.0) return true;
    const double scale = c / q;
    b.fn *= scale;
    b.ft *= scale;
    b.mn *= scale;
    b.mt *= scale;
    b.damage = 1.0 - c;
    return false;
  }

 private:
  double ratio_;  // softening displacement / elastic displacement at the strength
};

}  // namespace

EffectSpec BondSoftening() {
  return {"bond_softening",
          "linear displacement softening of each bond after its strength, over softening_ratio times "
          "its elastic displacement at the strength",
          StageMask::Only(Stage::kDiametral),
          {{"softening_ratio", "-", 3.0, 0.01, 100.0, true}},
          [](const EffectValues& v) {
            return std::make_shared<BondHooksEffect>(std::make_shared<LinearSoftening>(v.at("softening_ratio")));
          }};
}

}  // namespace agglofit::protocol::effects
