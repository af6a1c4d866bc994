// machine_compliance: the testing machine's own deflection in the recorded displacement.
//
// The simulation's platens are rigid and dL/D is their true approach. A lab machine records the
// crosshead travel, and between the crosshead and the tablet sit the frame, the load cell, the
// adapters and the platens, a spring in series with the tablet that deflects by P / k under the
// platen force P. Lab curves therefore rise less steeply than the tablet alone would, the more so
// the softer the load train, and their slope depends on the machine. Here each recorded row gains P
// / (k D), with P the row's platen force (the mean of top and bottom) and D the tablet diameter:
// the force and everything the tablet does are unchanged, only the displacement is recorded as the
// machine sees it. Signature on the curve: every point moves right by sigma_1 pi t / (2 k) (t the
// thickness), so the rise is softer by a constant series compliance, the peak stress is the same
// and sits at a larger dL/D, and the post-peak fall is steeper: as the force falls the machine's
// spring gives its deflection back. Where the tablet softens faster than the machine's spring, the
// recorded dL/D would go back (snap-back); the simulated platens still close at their speed, and
// the diametral stage records only rows whose travel advances, so the curve shows the sudden drop at
// constant travel that a real crosshead, which cannot go back, records. k -> infinity is the paper's rigid platens. Range: a tabletop
// universal testing machine has a frame of 10-100 N/um in series with a 0.5-5 kN load cell and
// platen fixtures of a similar order, about 1e7 N/m (10 N/um, the default) for the whole load
// train; a texture analyser or a soft small-capacity load cell goes down to 1e5 N/m, and 1e10 N/m
// is rigid for a 5-13 mm tablet (at its ~100 N failure load, 10 nm or less than 1e-5 D). The shift
// in dL/D at a given sigma_1 scales with the thickness: a simulated tablet smaller than the lab's
// reproduces a lab machine of stiffness k_lab at k = k_lab t / t_lab (e.g. k_lab / 4 at the paper's
// 1:4 scale), which is why the range reaches down to 1e3 N/m. Parameters: stiffness_N_m k [N/m],
// 1e3-1e10 (log), default 1e7. Acts in the diametral stage (the recorded rows).
#include <cmath>

#include "agglofit/protocol/effects/effect.h"
#include "agglofit/protocol/protocol.h"

namespace agglofit::protocol::effects {

namespace {

class Compliance final : public Effect {
 public:
  explicit Compliance(double k) : k_(k) {}
  void Measure(const MeasureContext& c, CurveRow& row) const override {
    const double p = 0.5 * (row.force_top + row.force_bottom);
    row.dLD += p / (k_ * c.diameter);
  }

 private:
  double k_;  // machine stiffness [N/m]
};

}  // namespace

EffectSpec MachineCompliance() {
  return {"machine_compliance",
          "testing machine's series spring k: each recorded dL/D gains P / (k D)",
          StageMask::Only(Stage::kDiametral),
          {{"stiffness_N_m", "N/m", 1e7, 1e3, 1e10, true}},
          [](const EffectValues& v) { return std::make_shared<Compliance>(v.at("stiffness_N_m")); },
          // The gap diagnosis's probe: the machine that moves the data's peak by a tenth of its dL/D on
          // this tablet, k = P_peak / (0.1 dLD_peak D) with P_peak = sigma_peak pi (D / 2) t. The
          // default 1e7 N/m is invisible on a small simulated tablet.
          [](const ProbeContext& c) {
            const double P = c.peak_sigma1_Pa * 3.141592653589793 * 0.5 * c.diameter_m * c.thickness_m;
            const double k = P / (0.1 * c.peak_dLD * c.diameter_m);
            return EffectValues{{{"stiffness_N_m", k > 0.0 && std::isfinite(k) ? k : 1e7}}};
          }};
}

}  // namespace agglofit::protocol::effects
