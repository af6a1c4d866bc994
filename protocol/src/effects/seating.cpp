// seating: the toe of a lab curve, where the platens bed into a rough, not quite round tablet edge.
//
// A lab tablet's edge is not the simulated tablet's (a rough sphere packing met by rigid planes):
// it has burrs and chips from the die, fine roughness, a slight ovality or a tilt between the
// faces, so the platens first crush a thin layer of asperities and bed in under little force before
// the full line of contact carries the load. Lab diametral curves therefore open with a toe, a
// concave-up stretch over the first tenths of a percent of dL/D, before the steady rise (testing
// standards remove it by "toe compensation"). Here the asperity layer is a softening spring in
// series with the tablet that saturates: each recorded row gains u = h (1 - exp(-sigma_1 /
// sigma_s)), with sigma_1 the row's P / (pi R t). At low force the layer's compliance h / sigma_s
// adds to the tablet's, so the displacement grows with little force; beyond a few sigma_s (5 % of h
// is left at 3 sigma_s) the layer is used up and the curve rises at the tablet's stiffness.
// Signature on the curve: a toe up to about sigma_s, then the paper's curve shifted right by
// exactly h; the peak stress is unchanged (the layer only adds displacement; it changes neither the
// force nor the tablet). Unlike machine_compliance, whose shift grows with sigma_1 all the way, the
// toe's shift stops at h. h and sigma_s are given as they show on a curve, so the values read off a
// lab curve carry over to a simulated tablet smaller than the lab's: a layer of depth h_lab crushed
// under a force P_s on a lab tablet is depth_over_D = h_lab / D_lab and sigma_s = P_s / (pi R_lab
// t_lab). The layer is taken as elastic (u follows the row's force): on the post-peak fall a point
// would move back left once the force is down to a few sigma_s, which at the default, 1/20 of a lab
// strength, is below where the stage stops (diametral.stop_fraction_of_peak, 0.3). This is not the
// protocol's seating (diametral.seating_*): that one brings the simulated platens to the tablet at
// a small preload so that the rough simulated tablet neither slides nor rolls, and dL/D counts from
// there; this effect adds the lab's toe on top, counted from zero force, so the first row (at the
// preload) already carries u of the preload. Parameters: depth_over_D h [-], 1e-5-0.05 (log),
// default 0.005 (50 um on a 10 mm tablet, about one starch grain across); saturation_sigma1_Pa
// sigma_s [Pa], 1e3-1e7 (log), default 5e4 (1/20 of the 0.5-1.1 MPa strengths of the paper's potato
// starch tablets: the toe is over a quarter of the way to the peak). Acts in the diametral stage
// (the recorded rows).
#include <cmath>

#include "agglofit/protocol/effects/effect.h"
#include "agglofit/protocol/protocol.h"

namespace agglofit::protocol::effects {

namespace {

class Toe final : public Effect {
 public:
  Toe(double depth_over_D, double saturation_sigma1) : h_(depth_over_D), sigma_s_(saturation_sigma1) {}
  void Measure(const MeasureContext& c, CurveRow& row) const override {
    const double sigma1 = 0.5 * (row.force_top + row.force_bottom) / c.area;
    row.dLD += -h_ * std::expm1(-sigma1 / sigma_s_);
  }

 private:
  double h_;        // depth of the asperity layer over D [-]
  double sigma_s_;  // its saturation stress, as sigma_1 [Pa]
};

}  // namespace

EffectSpec Seating() {
  return {"seating",
          "toe of an asperity layer crushed in series: each recorded dL/D gains h (1 - exp(-sigma_1 / sigma_s))",
          StageMask::Only(Stage::kDiametral),
          {{"depth_over_D", "-", 0.005, 1e-5, 0.05, true}, {"saturation_sigma1_Pa", "Pa", 5e4, 1e3, 1e7, true}},
          [](const EffectValues& v) {
            return std::make_shared<Toe>(v.at("depth_over_D"), v.at("saturation_sigma1_Pa"));
          }};
}

}  // namespace agglofit::protocol::effects
