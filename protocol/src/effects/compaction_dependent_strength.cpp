// compaction_dependent_strength: bond strength that follows the tablet's compaction.
//
// The paper's fit needed sigma_c = 3.6 MPa at 38 MPa against 12 MPa over 76-153 MPa (Sec. 4.2.2,
// Fig. 13): its lab tablets bond weaker per area when compacted less, beyond the smaller bond area
// that Eq. 13 already gives them (Alderborn's change of binding mechanism between low and
// intermediate pressures, which the paper cites). pressure_dependent_strength models that per bond,
// from each pair's own overlap, and so also spreads the strengths within every tablet (a weakest-link
// effect that lowers sigma_f at every pressure). This effect keeps one strength per tablet: every
// bond's sigma_c and tau_c are the scenario's times (delta_mean / (f_ref r_mean))^alpha, delta_mean the
// mean residual overlap of the tablet's bonded pairs and r_mean its mean particle radius, both when
// the bonds form; f_ref is the value of delta_mean / r_mean at the reference compaction, by default
// 0.175 (153 MPa, the paper's pressure: 0.173 on the 120,000-particle tablet, 0.176-0.178 on
// 1,000-particle ones), so that there the scenario's strength holds and the paper's fit keeps its
// meaning. Measured on 1,000-particle tablets: delta_mean / r_mean is 0.078, 0.122 and 0.154 at 38, 76
// and 116 MPa (x 0.44, 0.69, 0.87 of 153 MPa's), so the paper's 12 -> 3.6 MPa at 38 MPa asks for
// alpha ~ ln 0.30 / ln 0.44 = 1.5. Signature on the curve: none within one test condition (a uniform
// factor is what sigma_c does); across compaction pressures sigma_f(sigma_z) rises faster, and the
// looser tablets fail earlier. alpha = 0 is the paper's constant strength bit for bit. Parameters:
// exponent alpha [-], 0-3, default 1; reference_overlap_fraction f_ref [-], 0.01-3, default 0.175 (not
// varied by the gap diagnosis: a scale sigma_c sets). Acts in the diametral stage (bond creation).
#include <cmath>

#include "agglofit/protocol/effects/effect.h"

namespace agglofit::protocol::effects {

namespace {

class TabletStrength final : public engine::BondHooks {
 public:
  TabletStrength(double alpha, double f_ref) : alpha_(alpha), f_ref_(f_ref) {}
  void OnCreate(const engine::BondSite& site, engine::ParallelBondState& b) const override {
    const double factor = std::pow(site.tablet_mean_overlap / (f_ref_ * site.tablet_mean_radius), alpha_);
    b.sigma_c *= factor;
    b.tau_c *= factor;
  }

 private:
  double alpha_;  // exponent [-]
  double f_ref_;  // reference mean overlap / mean radius [-]
};

}  // namespace

EffectSpec CompactionDependentStrength() {
  return {"compaction_dependent_strength",
          "every bond's sigma_c and tau_c times (delta_mean / (f_ref r_mean))^alpha, delta_mean the tablet's mean "
          "overlap of bonded pairs at bond creation",
          StageMask::Only(Stage::kDiametral),
          {{"exponent", "-", 1.0, 0.0, 3.0, false, true, 0.0}, {"reference_overlap_fraction", "-", 0.175, 0.01, 3.0, true, false}},
          [](const EffectValues& v) {
            return std::make_shared<BondHooksEffect>(
                std::make_shared<TabletStrength>(v.at("exponent"), v.at("reference_overlap_fraction")));
          }};
}

}  // namespace agglofit::protocol::effects
