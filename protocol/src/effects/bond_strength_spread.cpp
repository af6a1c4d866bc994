// bond_strength_spread: a Weibull spread of the bond strength.
//
// The paper gives every bond the same sigma_c and tau_c. A real binder bridge is not that uniform: its
// cross-section, its flaws and its local density vary, and brittle strengths follow a weakest-link
// (Weibull) law. Lab tablets of one batch break at strengths that scatter by 5-15 % and often show
// damage (a softer, curved rise) before the peak. Here each bond draws one factor X from a Weibull
// distribution with modulus m and unit mean, P(X <= x) = 1 - exp(-(x / lambda)^m) with
// lambda = 1 / Gamma(1 + 1/m), and its sigma_c and tau_c are the scenario's times X (one factor for
// both: the flaws of one bridge weaken it in tension and shear alike). The draw depends on the bond
// model's seed and the two particle ids only (reproducible, independent of threads and order).
// Signature on the curve: weak bonds break early, so the rise bends over before the peak, the peak is
// lower and later than the uniform model's at the same mean strength, and the post-peak fall is more
// gradual. Large m is the paper's model (X -> 1); m = 1 is an exponential spread.
// Parameters: weibull_modulus m [-], 1-100, default 5. Acts in the diametral stage (bond creation).
#include <cmath>

#include "agglofit/protocol/effects/effect.h"

namespace agglofit::protocol::effects {

namespace {

class WeibullStrength final : public engine::BondHooks {
 public:
  explicit WeibullStrength(double m) : m_(m), lambda_(1.0 / std::tgamma(1.0 + 1.0 / m)) {}
  void OnCreate(const engine::BondSite& site, engine::ParallelBondState& b) const override {
    // 53 bits of the bond's seed as a uniform u in (0, 1), then the inverse of the Weibull CDF.
    const double u = (static_cast<double>(site.seed >> 11) + 0.5) * 0x1.0p-53;
    const double x = lambda_ * std::pow(-std::log1p(-u), 1.0 / m_);
    b.sigma_c *= x;
    b.tau_c *= x;
  }

 private:
  double m_, lambda_;
};

}  // namespace

EffectSpec BondStrengthSpread() {
  return {"bond_strength_spread",
          "Weibull spread (modulus m, unit mean) of each bond's sigma_c and tau_c",
          StageMask::Only(Stage::kDiametral),
          {{"weibull_modulus", "-", 5.0, 1.0, 100.0, true}},
          [](const EffectValues& v) {
            return std::make_shared<BondHooksEffect>(std::make_shared<WeibullStrength>(v.at("weibull_modulus")));
          }};
}

}  // namespace agglofit::protocol::effects
