// The effect layer (protocol/effects/effect.h): the registry, the baseline with every effect off, and
// the engine's bond hooks. Each effect's own tests (a closed form or a limiting case) are in
// effects/<name>_test.cpp.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "agglofit/engine/checkpoint.h"
#include "agglofit/protocol/bonded_stage.h"
#include "agglofit/protocol/effects/effect.h"
#include "agglofit/protocol/protocol.h"
#include "fixtures/shared_tablets.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::protocol;

TEST(EffectRegistry, EveryEffectDeclaresItsStagesAndParametersWithinTheirBounds) {
  ASSERT_FALSE(EffectRegistry().empty());
  for (const EffectSpec& e : EffectRegistry()) {
    EXPECT_FALSE(e.name.empty());
    EXPECT_FALSE(e.summary.empty()) << e.name;
    EXPECT_FALSE(e.stages.Empty()) << e.name << " acts in no stage";
    EXPECT_EQ(&e, FindEffect(e.name));
    for (const EffectParameter& p : e.parameters) {
      EXPECT_FALSE(p.unit.empty()) << e.name << "." << p.key;
      EXPECT_LT(p.lo, p.hi) << e.name << "." << p.key;
      EXPECT_GE(p.default_value, p.lo) << e.name << "." << p.key;
      EXPECT_LE(p.default_value, p.hi) << e.name << "." << p.key;
      if (p.log) {
        EXPECT_GT(p.lo, 0.0) << e.name << "." << p.key << " is fitted on a log scale";
      }
    }
  }
}

TEST(EffectRegistry, AnUnknownEffectOrAParameterOutOfRangeIsNamedAtLoadTime) {
  try {
    ParseScenario({{"effects", {{"bond_strenght_spread", nlohmann::json::object()}}}});
    FAIL() << "expected a ConfigError";
  } catch (const engine::ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("$.effects.bond_strenght_spread"), std::string::npos) << m;
    EXPECT_NE(m.find("bond_strength_spread"), std::string::npos) << m << " (the known effects)";
  }
  try {
    ParseScenario({{"effects", {{"bond_strength_spread", {{"weibull_modulus", 0.2}}}}}});
    FAIL() << "expected a ConfigError";
  } catch (const engine::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("$.effects.bond_strength_spread.weibull_modulus"), std::string::npos) << e.what();
  }
}

// The whole protocol with every registered effect present but switched off gives the baseline's
// curve bit for bit (the baseline: the shared uninterrupted run of the same scenario).
TEST(Effects, EveryEffectOffGivesTheBaselineBitForBit) {
  nlohmann::json j = shared::ProtocolScenario();
  for (const EffectSpec& e : EffectRegistry()) j["effects"][e.name] = {{"enabled", false}};
  const Scenario s = ParseScenario(j);
  EXPECT_TRUE(s.effects.empty());
  EXPECT_TRUE(s.engine.model.bond.hooks.empty());
  const ProtocolResult r = RunProtocol(s, ProtocolOptions{});
  const shared::DiametralSummary base = shared::ReadDiametralSummary(shared::ProtocolRunDir());
  ASSERT_EQ(base.curve.size(), r.diametral.curve.size());
  EXPECT_EQ(0, std::memcmp(base.curve.data(), r.diametral.curve.data(), base.curve.size() * sizeof(CurveRow)))
      << "the curve differs from the baseline's";
  EXPECT_EQ(base.bonds_broken, r.diametral.bonds_broken);
}

// An effect switched on with a parameter at its declared off value (EffectParameter::off_value, where
// the gap diagnosis weakens a failed probe towards) is the baseline: the bonded stage on the shared
// relaxed tablet gives the curve of the run without the effect, bit for bit.
TEST(Effects, AnEffectAtItsOffValueGivesTheBaselineBitForBit) {
  const ProtocolCheckpoint relaxed = ReadProtocolCheckpoint(CheckpointPath(shared::ProtocolRunDir(), Stage::kRelaxation));
  nlohmann::json run = shared::ProtocolScenario();
  run["diametral"]["max_dLD"] = 0.02;
  const ProtocolResult base = RunBondedStage(relaxed, run);
  ASSERT_GT(base.diametral.bonds_broken, 0u) << "the window should break bonds";
  int declared = 0;
  for (const EffectSpec& e : EffectRegistry())
    for (const EffectParameter& p : e.parameters) {
      if (!std::isfinite(p.off_value)) continue;
      ++declared;
      EXPECT_GE(p.off_value, p.lo) << e.name << "." << p.key;
      EXPECT_LE(p.off_value, p.hi) << e.name << "." << p.key;
      nlohmann::json with = run;
      with["effects"][e.name][p.key] = p.off_value;
      const ProtocolResult r = RunBondedStage(relaxed, with);
      ASSERT_EQ(base.diametral.curve.size(), r.diametral.curve.size()) << e.name << "." << p.key;
      EXPECT_EQ(0, std::memcmp(base.diametral.curve.data(), r.diametral.curve.data(), base.diametral.curve.size() * sizeof(CurveRow)))
          << e.name << " with " << p.key << " = " << p.off_value << ": the curve differs from the baseline's";
    }
  EXPECT_GE(declared, 4) << "pressure_dependent_strength, compaction_dependent_strength, bond_size_spread and contact_adhesion declare one";
}

// The engine's hook after the strength is reached: a hook that keeps the bond lets a pulled pair
// stay bonded past its strength; without it the bond breaks in tension.
class KeepBonds final : public engine::BondHooks {
 public:
  bool OnStrengthReached(engine::ParallelBondState&, engine::BondBreak) const override { return false; }
};

TEST(BondHooks, AHookCanKeepABondPastItsStrength) {
  auto pull = [](bool keep) {
    Model m = ModelFrom({{"bond", {{"sigma_c_Pa", 1e6}}}});
    m.gravity = Vec3::Zero();
    if (keep) m.bond.hooks.push_back(std::make_shared<KeepBonds>());
    Simulation sim(m, TwoSpheres(20e-6, 20e-6, 39e-6, Vec3(-0.05, 0, 0), Vec3(0.05, 0, 0)));
    sim.FormBonds();
    for (int k = 0; k < 2000; ++k) sim.Step();
    return sim.state().bonds.CountIntact();
  };
  EXPECT_EQ(0u, pull(false));
  EXPECT_EQ(1u, pull(true));
}

}  // namespace
}  // namespace agglofit::testing
