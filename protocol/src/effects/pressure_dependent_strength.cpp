// pressure_dependent_strength: bond strength that rises with the local compaction.
//
// The paper gives the bonds one sigma_c at every compaction pressure. Its lab tablets' sigma_f is
// linear in sigma_z over 38-153 MPa, while the DEM's with constant bonds rises faster than linearly
// (Sec. 4.2.2, Fig. 13b), and the fit at 38 MPa needed sigma_c = 3.6 instead of 12 MPa: a
// sim-to-real gap of the model itself. The larger bond area at higher pressure is already in Eq.
// 13; what the constant sigma_c leaves out is that a contact pressed harder also bonds better per
// area (more plastic flattening, closer surfaces, more binder in the gap; the change of binding
// mechanism the paper cites from Alderborn). Here each bond's sigma_c and tau_c are the scenario's
// times (delta / (f_ref r*))^alpha, with delta the pair's overlap when the bond forms (the residual
// overlap), r* = ri rj / (ri + rj), f_ref a fixed reference overlap fraction and alpha >= 0. f_ref
// defaults to the mean of delta / r* over the bonds of a tablet compacted at 153 MPa (the paper's
// pressure): at the default alpha = 1 the mean bond strength there stays the scenario's, so the
// paper's fit at 153 MPa keeps its meaning (for another alpha the mean factor there is E[x^alpha] /
// E[x]^alpha, x = delta / r*), and looser tablets get weaker bonds. Measured with this engine
// (default PSD, piston at 4e-3 m/s, 1,000 particles, packing seeds 1 and 2): at 153 MPa the mean of
// delta / r* is 0.324 and 0.329 (geometric mean 0.21, median 0.26; rb 8.4 um against Fig. 14's
// 8.2), so f_ref = 0.33; at 38 MPa it is 0.145 for both (the shared 300-particle test tablet:
// 0.159), x 0.44. The paper's 12 -> 3.6 MPa at 38 MPa (x 0.30) then suggests alpha ~ ln 0.30 / ln
// 0.44 = 1.5, or 1.1 with Fig. 14's mean overlaps (delta ~ rb^2 by Eq. 13: x 0.34), although the
// paper kept 12 MPa at 76 MPa where such an alpha lowers the strengths too; the default alpha = 1
// is a round value below both, and a fit over the pressures decides. Within one tablet the factor
// also spreads the strengths with the overlaps (deep contacts bond strongly; at 153 MPa a tenth of
// the bonds get less than 0.17 of sigma_c at alpha = 1, another tenth more than 2.1 times it).
// Signature on the curve: at the reference pressure a strength spread tied to the overlaps, the
// mean kept; across pressures sigma_f(sigma_z) rises more slowly at low pressure and comes closer
// to linear. alpha = 0 is the paper's constant strength bit for bit. Parameters: exponent alpha
// [-], 0-3, default 1; reference_overlap_fraction f_ref [-], 0.01-3, default 0.33. Acts in the
// diametral stage (bond creation; it reads the overlaps that stages 1-4 left).
#include <cmath>

#include "agglofit/protocol/effects/effect.h"

namespace agglofit::protocol::effects {

namespace {

class OverlapStrength final : public engine::BondHooks {
 public:
  OverlapStrength(double alpha, double f_ref) : alpha_(alpha), f_ref_(f_ref) {}
  void OnCreate(const engine::BondSite& site, engine::ParallelBondState& b) const override {
    const double r_eff = site.r_i * site.r_j / (site.r_i + site.r_j);
    const double factor = std::pow(site.overlap / (f_ref_ * r_eff), alpha_);
    b.sigma_c *= factor;
    b.tau_c *= factor;
  }

 private:
  double alpha_;  // exponent [-]
  double f_ref_;  // reference overlap / r* [-]
};

}  // namespace

EffectSpec PressureDependentStrength() {
  return {"pressure_dependent_strength",
          "each bond's sigma_c and tau_c times (delta / (f_ref r*))^alpha, delta its pair's overlap at bond "
          "creation",
          StageMask::Only(Stage::kDiametral),
          {{"exponent", "-", 1.0, 0.0, 3.0, false, true, 0.0}, {"reference_overlap_fraction", "-", 0.33, 0.01, 3.0, true, false}},
          [](const EffectValues& v) {
            return std::make_shared<BondHooksEffect>(
                std::make_shared<OverlapStrength>(v.at("exponent"), v.at("reference_overlap_fraction")));
          }};
}

}  // namespace agglofit::protocol::effects
