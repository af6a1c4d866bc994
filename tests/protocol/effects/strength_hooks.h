#pragma once
// What the tests of the strength effects share (pressure_dependent_strength, compaction_dependent_strength):
// the effect's bond hooks at an exponent and a reference overlap fraction, and the strengths a bond gets
// at a site from 12 MPa (tensile) and 20 MPa (shear), its radius and stiffness left as they were; and the
// shared tablet with its bonds formed.
#include <memory>
#include <string>
#include <utility>

#include "agglofit/protocol/effects/effect.h"
#include "agglofit/protocol/protocol.h"
#include "fixtures/shared_tablets.h"
#include "test_util.h"

namespace agglofit::testing {

inline std::shared_ptr<const engine::BondHooks> StrengthHooks(const std::string& effect, double alpha, double f_ref) {
  return protocol::FindEffect(effect)->make({{{"exponent", alpha}, {"reference_overlap_fraction", f_ref}}})->BondHooks();
}

inline std::pair<double, double> StrengthsAt(const engine::BondHooks& h, const engine::BondSite& site) {
  engine::ParallelBondState b;
  b.rb = 6e-6;
  b.kn_b = 5.5e12;
  b.sigma_c = 12e6;
  b.tau_c = 20e6;
  h.OnCreate(site, b);
  EXPECT_EQ(6e-6, b.rb);
  EXPECT_EQ(5.5e12, b.kn_b);
  return {b.sigma_c, b.tau_c};
}

// The shared relaxed tablet (38 MPa) with its bonds formed under `effects` (the scenario's "effects"
// object), no step taken since: its positions are those the bonds formed at.
inline State SharedTabletBonded(const nlohmann::json& effects) {
  nlohmann::json j = shared::ProtocolScenario();
  j["effects"] = effects;
  protocol::ProtocolCheckpoint t =
      protocol::ReadProtocolCheckpoint(protocol::CheckpointPath(shared::ProtocolRunDir(), protocol::Stage::kRelaxation));
  Simulation sim(protocol::ParseScenario(j).engine.model, std::move(t.state));
  sim.FormBonds();
  return sim.state();
}

}  // namespace agglofit::testing
