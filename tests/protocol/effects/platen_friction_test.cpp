// platen_friction (protocol/src/effects/platen_friction.cpp): a sphere pressed on a sliding platen
// reaches the tangential force friction x F_n; on the shared tablet frictionless platens push it
// only along their normal.
#include <cmath>
#include <variant>

#include "agglofit/protocol/bonded_stage.h"
#include "agglofit/protocol/effects/effect.h"
#include "fixtures/shared_tablets.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::protocol;

// A 20 um sphere held 0.1 um into a platen (normal +y) that slides along x at 1 mm/s, the forces
// evaluated step after step: the normal force is the loading line k1 delta with k1 = 5 r p_y = 3e4 N/m
// (Eq. 4, r* = r against a wall), and the tangential spring, growing by kt v dt = 9e-5 N a step, hits
// the Coulomb limit within a few tens of steps and slides there: |F_t| = friction x F_n, against the
// platen's motion. Effect off: the paper's wall friction, 0.1.
TEST(PlatenFriction, ASpherePressedOnASlidingPlatenReachesFrictionTimesTheNormalForce) {
  const double r = 20e-6, delta = 1e-7, fn = 3e4 * delta;
  auto slide = [&](const double* friction) {
    Model m = ModelFrom({{"gravity_m_s2", 0.0}});
    if (friction) {
      ContactLaw walls = m.wall_contact;
      FindEffect("platen_friction")->make({{{"friction", *friction}}})->BondedWallLaw(m.wall_contact, walls);
      m.wall_contact = walls;
    }
    State s;
    s.particles.Add(Vec3(0, r - delta, 0), r, 1540.0 * 1e6, 1);
    Simulation sim(m, std::move(s));
    const std::size_t w = sim.AddWall(Wall::Plane("platen_bottom", Vec3::Zero(), Vec3::UnitY()));
    sim.mutable_state().walls[w].velocity = Vec3(1e-3, 0, 0);
    for (int k = 0; k < 200; ++k) EXPECT_TRUE(sim.EvaluateForces().ok());
    return sim.state().walls[w].force;
  };
  for (double mu : {0.0, 0.3, 1.0}) {
    const Vec3 f = slide(&mu);
    ExpectRelNear(-fn, f.y(), 1e-9, "normal force on the platen, friction " + std::to_string(mu));
    EXPECT_NEAR(-mu * fn, f.x(), 1e-9 * fn) << "tangential force on the platen, friction " << mu;
    EXPECT_EQ(0.0, f.z());
  }
  const Vec3 paper = slide(nullptr);
  EXPECT_NEAR(-0.1 * fn, paper.x(), 1e-9 * fn) << "the paper's wall friction";
}

// The bonded stage on the shared relaxed tablet with frictionless platens: at the peak each platen's
// force is along y only (every particle-platen contact pushes along the platen's normal), where the
// paper's friction leaves tangential components.
TEST(PlatenFriction, OnATabletFrictionlessPlatensPushOnlyAlongTheirNormal) {
  nlohmann::json run = shared::ProtocolScenario();
  run["effects"]["platen_friction"] = {{"friction", 0.0}};
  ProtocolOptions keep_peak;
  keep_peak.peak_snapshot = true;
  const ProtocolResult r =
      RunBondedStage(ReadProtocolCheckpoint(CheckpointPath(shared::ProtocolRunDir(), Stage::kRelaxation)), run, keep_peak);
  int platens = 0;
  for (const Snapshot::WallLoad& w : r.diametral.peak.walls) {
    if (w.name != "platen_bottom" && w.name != "platen_top") continue;
    ++platens;
    EXPECT_GT(std::abs(w.force.y()), 0.0) << w.name;
    EXPECT_EQ(0.0, w.force.x()) << w.name;
    EXPECT_EQ(0.0, w.force.z()) << w.name;
  }
  EXPECT_EQ(2, platens);
  // The paper's platens (friction 0.1; the shared run's last state) pull sideways too.
  const State paper = ReadProtocolCheckpoint(CheckpointPath(shared::ProtocolRunDir(), Stage::kDiametral)).state;
  double sideways = 0.0;
  for (const Wall& w : paper.walls)
    if (w.name == "platen_bottom" || w.name == "platen_top") sideways += std::hypot(w.force.x(), w.force.z());
  EXPECT_GT(sideways, 0.0);
}

}  // namespace
}  // namespace agglofit::testing
