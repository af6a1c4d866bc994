// contact_adhesion: the contacts' adhesion kept in the bonded stage, a cohesion beside the bonds.
//
// The paper's contact law has a Luding-type adhesive branch (Eq. 2, 8): below the line -k_c delta_n
// the normal force follows it, so a contact resists being pulled apart. It holds the compact
// together in the die and during relaxation, and at bond formation the paper switches it off (SPEC
// "Parallel bonds"; WithoutAdhesion in the diametral stage), so that in diametral compression all
// tension is carried by the bonds. Starch grains at the paper's 17 % moisture keep their liquid
// bridges and van der Waals attraction whether or not a binder bridge joins them, and lab tablets
// show it: fragments still cohere after the main crack, the fall after the peak is gradual, with a
// residual strength, most of all in the ductile (gluten) tablets. Here the bonded stage's adhesive
// stiffness is kc_factor x the compaction law's k_c (with the same r* scaling, Eq. 8); the rest of
// the law is the paper's. Each contact, bonded or not, then holds a tension up to its pull-off
// force k_c k_2 delta_n0 / (k_2 + k_c) (where its elastic unloading line meets the adhesive line;
// delta_n0 its plastic overlap), and its Coulomb limit grows by mu k_c delta_n (Luding's shift of
// Eq. 6). Signature on the curve: the rise barely changes (the adhesive branch acts on contacts
// pulled below zero force, and the friction limit of a compressed contact grows by mu k_c delta_n,
// small against mu f_n since k_c << k_1), the peak is higher (on the 300-particle test tablet at 38
// MPa, one packing: sigma_f 0.16 MPa without, 0.20 at kc_factor 1, 0.27 at 4), and after the peak
// the contacts that lose their bonds still hold, so the fall is expected to be slower, with a
// residual tail, more ductile-looking. kc_factor = 0 is the paper's model exactly. The linear
// contact law has no adhesion: the effect changes nothing there. Parameters: kc_factor [-], 0-10
// (linear, so that the paper's 0 is inside), default 1 (the compaction value, Table 1's k_c = 300
// N/m at the mean radius). Acts in the diametral stage (the particle contact law).
#include <variant>

#include "agglofit/protocol/effects/effect.h"

namespace agglofit::protocol::effects {

namespace {

class Adhesion final : public Effect {
 public:
  explicit Adhesion(double factor) : factor_(factor) {}
  void BondedContactLaw(const engine::ContactLaw& compaction, engine::ContactLaw& bonded) const override {
    const auto* from = std::get_if<engine::PaperContactLaw>(&compaction);
    auto* to = std::get_if<engine::PaperContactLaw>(&bonded);
    if (from && to) to->kc_coef = factor_ * from->kc_coef;
  }

 private:
  double factor_;  // on the compaction law's k_c [-]
};

}  // namespace

EffectSpec ContactAdhesion() {
  return {"contact_adhesion",
          "the contacts' adhesive branch (k_c x kc_factor) kept in the bonded stage, a cohesion beside the bonds",
          StageMask::Only(Stage::kDiametral),
          {{"kc_factor", "-", 1.0, 0.0, 10.0, false, true, 0.0}},
          [](const EffectValues& v) { return std::make_shared<Adhesion>(v.at("kc_factor")); }};
}

}  // namespace agglofit::protocol::effects
