// platen_friction: the friction between the platens and the tablet, set free of the die wall's.
//
// The paper's model has one particle-wall law, the particle law with the wall friction mu_pw = 0.1
// (Table 1) and no adhesion (engine ForWalls), and uses it for every wall: the die in compaction
// and, the same law, the platens in diametral compression. A die is polished steel; the platens of
// a testing machine are plain, often unlubricated steel (and Brazilian-test practice sometimes adds
// paper or cardboard strips), so the platen-tablet friction need not be the die wall's. It decides
// how the loaded zone under each platen deforms: friction keeps the particles there from slipping
// outwards, so the zone is confined and a wedge of crushed material forms under the platen (one
// reading of the Y-shaped cracks of the paper's Fig. 10a); frictionless platens let it spread. Here
// the platens' wall law in the bonded stage is the paper's with mu_pw replaced by the effect's
// coefficient (the Coulomb limit of each particle-platen contact is friction x f_n). Expected
// signature on the curve: more friction gives a stiffer rise and later crushing at the platens, so
// a higher peak and a crack that starts nearer the centre; less friction gives a softer rise,
// earlier crushing under the platens and more shear breaks there. The central tension is set by P,
// so sigma_f of a clean central crack is expected to change less than the curve's shape and the
// crack pattern do. On a tablet ten particles across, which spheres meet the platens outweighs the
// trend: the 300-particle test tablet at 38 MPa gave sigma_f 0.09, 0.16, 0.05 and 0.07 MPa at
// friction 0, 0.1, 0.3 and 1, so judge the effect on tablets of thousands of particles. With
// friction 0 nothing but the tablet's own balance holds it sideways; the seating checks report a
// tablet that slides (SeatingCheck). friction = engine.contact.wall_friction (0.1 by default) is
// the paper's model. Parameters: friction [-], 0-1 (linear, so that frictionless platens are
// inside), default 0.3 (dry steel on a compacted powder: wall friction coefficients of
// pharmaceutical and food powders on unlubricated steel are mostly 0.2-0.5). Acts in the diametral
// stage (the platens' wall law, from the seating on).
#include <variant>

#include "agglofit/protocol/effects/effect.h"

namespace agglofit::protocol::effects {

namespace {

class Friction final : public Effect {
 public:
  explicit Friction(double mu) : mu_(mu) {}
  void BondedWallLaw(const engine::ContactLaw& /*compaction_walls*/, engine::ContactLaw& bonded_walls) const override {
    std::visit([&](auto& law) { law.mu = mu_; }, bonded_walls);
  }

 private:
  double mu_;  // platen-particle sliding friction [-]
};

}  // namespace

EffectSpec PlatenFriction() {
  return {"platen_friction",
          "friction coefficient of the platens in the bonded stage, instead of the die wall's mu_pw",
          StageMask::Only(Stage::kDiametral),
          {{"friction", "-", 0.3, 0.0, 1.0, false}},
          [](const EffectValues& v) { return std::make_shared<Friction>(v.at("friction")); }};
}

}  // namespace agglofit::protocol::effects
