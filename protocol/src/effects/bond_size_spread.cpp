// bond_size_spread: a lognormal spread of the bond size.
//
// The paper's radius rule (Eq. 13) gives every bond one cross-section, pi rb^2 = pi r_mean
// delta_n0_mean. Real binder bridges differ in size: the contact areas of a compacted powder spread
// with the local pressure and the particle sizes (the overlaps of the bonded pairs of a tablet
// spread widely; the "local" radius rule, rb^2 = r* delta_n, ties the size to them). Here, apart
// from any geometry, each bond draws one factor X from a lognormal distribution with unit mean and
// coefficient of variation cv, X = exp(s Z - s^2 / 2) with s^2 = ln(1 + cv^2) and Z standard
// normal, and its cross-section is the radius rule's times X (rb times sqrt(X)). The area has the
// unit mean, not the radius, because Eq. 13 fixes the mean area: the total bonded area, the bonds'
// mean normal stiffness kn_b A and mean tensile capacity sigma_c A stay the paper's, only their
// spread is new. Stiffness per area (kn_b, kt_b) and strength per area (sigma_c, tau_c) stay as
// they are: they are properties of the binder, only the size of the bridge varies (a bond's bending
// and twisting capacities, ~ rb^3, spread more than its tensile one, ~ rb^2). The draw depends on
// the bond model's seed and the two particle ids only, in a stream of its own (independent of
// bond_strength_spread's draw from the same seed). Signature on the curve: unlike a strength
// spread, a larger bond is stiffer in proportion to its capacity, so in pure tension every bond
// still breaks at the same stretch sigma_c / kn_b; the spread acts through load sharing (stiff
// bonds draw load from their neighbours) and through bending (capacity ~ rb^3, stiffness ~ rb^4: a
// large bond breaks at a smaller rotation). Expected: a milder version of the strength spread's
// signature (the rise bends over earlier, a lower peak, a more gradual fall) with the initial slope
// kept (the mean stiffness is the paper's). cv = 0 is the paper's model bit for bit. A large cv
// makes a few bonds much stiffer: the time-step guard counts them when the bonds form. Parameters:
// area_cv [-], 0-2, default 0.5. Acts in the diametral stage (bond creation).
#include <cmath>

#include "agglofit/protocol/effects/effect.h"

namespace agglofit::protocol::effects {

namespace {

constexpr std::uint64_t kStream = 0x73697a65;  // "size": this effect's draws apart from other effects'

// 53 bits of a seed as a uniform u in (0, 1).
double Uniform(std::uint64_t seed) { return (static_cast<double>(seed >> 11) + 0.5) * 0x1.0p-53; }

class LognormalSize final : public engine::BondHooks {
 public:
  explicit LognormalSize(double cv) : s_(std::sqrt(std::log1p(cv * cv))) {}
  void OnCreate(const engine::BondSite& site, engine::ParallelBondState& b) const override {
    // Box-Muller from two uniforms of the bond's own stream.
    const std::uint64_t seed = engine::MixSeed(site.seed, kStream, 0);
    const double u1 = Uniform(seed), u2 = Uniform(engine::MixSeed(seed, kStream, 1));
    const double z = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * engine::kPi * u2);
    const double area_factor = std::exp(s_ * z - 0.5 * s_ * s_);
    b.rb *= std::sqrt(area_factor);
  }

 private:
  double s_;  // standard deviation of ln X
};

}  // namespace

EffectSpec BondSizeSpread() {
  return {"bond_size_spread",
          "lognormal spread (unit mean, coefficient of variation area_cv) of each bond's cross-section",
          StageMask::Only(Stage::kDiametral),
          {{"area_cv", "-", 0.5, 0.0, 2.0, false, true, 0.0}},
          [](const EffectValues& v) {
            return std::make_shared<BondHooksEffect>(std::make_shared<LognormalSize>(v.at("area_cv")));
          }};
}

}  // namespace agglofit::protocol::effects
