// seating (protocol/src/effects/seating.cpp): the toe h (1 - exp(-sigma_1 / sigma_s)) on rows made by
// hand, and on the shared tablet's bonded stage a curve that beyond saturation is the baseline's
// shifted by exactly h.
#include <algorithm>
#include <cmath>

#include "agglofit/protocol/bonded_stage.h"
#include "agglofit/protocol/effects/effect.h"
#include "fixtures/shared_tablets.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::protocol;

std::shared_ptr<const Effect> Toe(double h, double sigma_s) {
  const EffectSpec* spec = FindEffect("seating");
  if (!spec) throw std::logic_error("seating is not registered");
  return spec->make({{{"depth_over_D", h}, {"saturation_sigma1_Pa", sigma_s}}});
}

// A 10 mm x 4.8 mm tablet (pi R t = 7.54e-5 m^2), a toe of 0.4 % of D saturating at 0.05 MPa.
TEST(Seating, ARowGainsTheToeOfItsStress) {
  const double h = 0.004, sigma_s = 5e4, area = kPi * 5e-3 * 4.8e-3;
  const auto toe = Toe(h, sigma_s);
  auto shift = [&](double sigma1) {
    CurveRow row{};
    row.dLD = 0.02;
    row.force_top = 0.9 * sigma1 * area;  // the mean of the two platens counts
    row.force_bottom = 1.1 * sigma1 * area;
    toe->Measure({1e-2, area}, row);
    EXPECT_EQ(0.9 * sigma1 * area, row.force_top) << "the force is recorded as it is";
    return row.dLD - 0.02;
  };
  EXPECT_EQ(0.0, shift(0.0)) << "no force, no toe";
  // Small forces: the toe's compliance h / sigma_s (its tangent at zero force).
  ExpectRelNear(h * 1e-3, shift(1e-3 * sigma_s), 1e-3, "toe at sigma_s / 1000");
  ExpectRelNear(h * (1.0 - std::exp(-1.0)), shift(sigma_s), 1e-12, "toe at sigma_s");
  ExpectRelNear(h * (1.0 - std::exp(-3.0)), shift(3.0 * sigma_s), 1e-12, "toe at 3 sigma_s");
  // Saturated: the whole depth.
  EXPECT_NEAR(h, shift(40.0 * sigma_s), 1e-15);
  EXPECT_LE(shift(40.0 * sigma_s), h);
}

// The bonded stage on the shared relaxed tablet with a toe against the shared baseline run of the
// same scenario: the same steps and forces bit for bit; each row moved right by the toe of its
// stress; beyond 10 sigma_s (e^-10 of h left) the curve is the baseline's shifted by the depth h.
TEST(Seating, OnATabletTheCurveBeyondSaturationIsShiftedByTheToeDepth) {
  const double h = 0.01, sigma_s = 5e3;
  nlohmann::json run = shared::ProtocolScenario();
  run["effects"]["seating"] = {{"depth_over_D", h}, {"saturation_sigma1_Pa", sigma_s}};
  const ProtocolResult r =
      RunBondedStage(ReadProtocolCheckpoint(CheckpointPath(shared::ProtocolRunDir(), Stage::kRelaxation)), run);
  const shared::DiametralSummary base = shared::ReadDiametralSummary(shared::ProtocolRunDir());
  ASSERT_GT(base.curve[base.peak_row].sigma1, 20.0 * sigma_s) << "the test's toe must saturate before the peak";
  const std::size_t n = std::min(base.curve.size(), r.diametral.curve.size());
  ASSERT_GT(n, base.peak_row) << "the run must reach the baseline's peak";
  std::size_t saturated = 0, toe = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const CurveRow& a = base.curve[i];
    const CurveRow& b = r.diametral.curve[i];
    ASSERT_EQ(a.step, b.step) << "row " << i;
    ASSERT_EQ(a.sigma1, b.sigma1) << "row " << i;
    EXPECT_NEAR(h * (1.0 - std::exp(-a.sigma1 / sigma_s)), b.dLD - a.dLD, 1e-14) << "row " << i;
    if (a.sigma1 >= 10.0 * sigma_s) {
      ++saturated;
      EXPECT_NEAR(h, b.dLD - a.dLD, h * std::exp(-10.0)) << "row " << i << " (saturated)";
    } else {
      ++toe;
    }
  }
  EXPECT_GT(saturated, 10u);
  EXPECT_GT(toe, 0u) << "rows in the toe";
}

}  // namespace
}  // namespace agglofit::testing
