// machine_compliance (protocol/src/effects/machine_compliance.cpp): a recorded row gains P / (k D),
// on a row made by hand and on every row of the shared tablet's bonded stage, whose forces stay the
// baseline's.
#include <algorithm>
#include <cmath>
#include <map>

#include "agglofit/protocol/bonded_stage.h"
#include "agglofit/protocol/effects/effect.h"
#include "fixtures/shared_tablets.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::protocol;

std::shared_ptr<const Effect> Compliance(double k) {
  const EffectSpec* spec = FindEffect("machine_compliance");
  if (!spec) throw std::logic_error("machine_compliance is not registered");
  return spec->make({{{"stiffness_N_m", k}}});
}

TEST(MachineCompliance, ARowGainsItsMeanPlatenForceOverKD) {
  // 30 and 50 N on a 10 mm tablet, a 2 N/um machine: P = 40 N deflects it by 20 um, 2e-3 of D.
  CurveRow row{};
  row.dLD = 0.01;
  row.force_top = 30.0;
  row.force_bottom = 50.0;
  Compliance(2e6)->Measure({1e-2, 3.8e-5}, row);
  EXPECT_NEAR(0.012, row.dLD, 1e-15);
  EXPECT_EQ(30.0, row.force_top) << "the machine records the force as it is";
  EXPECT_EQ(50.0, row.force_bottom);
  // The registry's stiff end is rigid for a lab tablet: a 5 mm tablet at 100 N moves by < 1e-5 D.
  const EffectParameter& k = FindEffect("machine_compliance")->parameters.at(0);
  CurveRow lab{};
  lab.force_top = lab.force_bottom = 100.0;
  Compliance(k.hi)->Measure({5e-3, 3.8e-5}, lab);
  EXPECT_LT(lab.dLD, 1e-5);
  EXPECT_GT(lab.dLD, 0.0);
}

// The bonded stage on the shared relaxed tablet with a soft machine against the shared baseline run
// of the same scenario: the same steps and forces bit for bit, and each row's dL/D larger by exactly
// P / (k D), with P and D taken from the baseline. The recorded travel only advances (a crosshead does
// not go back): where the machine gives its deflection back faster than the platens close, the row is
// not recorded, so rows are matched by their step. The run may stop a few rows earlier (the stop rule
// reads the recorded dL/D).
TEST(MachineCompliance, OnATabletEveryRowIsShiftedByPOverKDAndTheForcesAreUnchanged) {
  const double k = 1e4;  // [N/m]: the ~0.03 N peak on the 0.4 mm tablet moves by ~7e-3 of D
  nlohmann::json run = shared::ProtocolScenario();
  run["effects"]["machine_compliance"] = {{"stiffness_N_m", k}};
  const ProtocolResult r =
      RunBondedStage(ReadProtocolCheckpoint(CheckpointPath(shared::ProtocolRunDir(), Stage::kRelaxation)), run);
  const shared::DiametralSummary base = shared::ReadDiametralSummary(shared::ProtocolRunDir());
  const double D = 2.0 * r.record.tablet_radius;
  std::map<std::int64_t, std::size_t> by_step;
  for (std::size_t i = 0; i < base.curve.size(); ++i) by_step[base.curve[i].step] = i;
  ASSERT_GT(r.diametral.curve.size(), 10u);
  double largest = 0.0, previous = -1.0;
  std::size_t matched = 0;
  for (const CurveRow& b : r.diametral.curve) {
    const auto it = by_step.find(b.step);
    if (it == by_step.end()) continue;  // past the baseline's last row
    const CurveRow& a = base.curve[it->second];
    ++matched;
    ASSERT_EQ(a.force_top, b.force_top) << "step " << b.step;
    ASSERT_EQ(a.force_bottom, b.force_bottom) << "step " << b.step;
    ASSERT_EQ(a.sigma1, b.sigma1) << "step " << b.step;
    const double shift = 0.5 * (a.force_top + a.force_bottom) / (k * D);
    EXPECT_NEAR(shift, b.dLD - a.dLD, 1e-14) << "step " << b.step;
    EXPECT_GT(b.dLD, previous) << "the recorded travel must advance, step " << b.step;
    previous = b.dLD;
    largest = std::max(largest, shift);
  }
  EXPECT_GT(matched, base.peak_row) << "the run must reach the baseline's peak";
  EXPECT_GT(largest, 1e-3) << "the test's machine must shift the curve visibly";
}

}  // namespace
}  // namespace agglofit::testing
