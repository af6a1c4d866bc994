// The one bonded-stage runner and the stage table behind it: which settings a cached tablet keeps,
// which the run brings, and what a resumed run may change.
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "agglofit/calibration/objective.h"
#include "agglofit/engine/checkpoint.h"
#include "agglofit/protocol/bonded_stage.h"
#include "agglofit/protocol/stage_settings.h"
#include "fixtures/shared_tablets.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::protocol;

TEST(StageSettings, EachSettingIsFirstReadByTheStageThatUsesIt) {
  EXPECT_EQ(Stage::kFilling, FirstStageReading("/engine/contact/k1_N_m"));
  EXPECT_EQ(Stage::kFilling, FirstStageReading("/engine/time_step_s"));
  EXPECT_EQ(Stage::kFilling, FirstStageReading("/sample/particles"));
  EXPECT_EQ(Stage::kCompaction, FirstStageReading("/compaction/sigma_z_Pa"));
  EXPECT_EQ(Stage::kUnloading, FirstStageReading("/unloading/piston_speed_m_s"));
  EXPECT_EQ(Stage::kRelaxation, FirstStageReading("/relaxation/max_steps"));
  // The bonds form at the start of the diametral stage: nothing before reads them.
  EXPECT_EQ(Stage::kDiametral, FirstStageReading("/engine/bond"));
  EXPECT_EQ(Stage::kDiametral, FirstStageReading("/engine/bond/radius_rule"));
  EXPECT_EQ(Stage::kDiametral, FirstStageReading("/diametral/platen_speed_m_s"));
  EXPECT_EQ(Stage::kDiametral, FirstStageReading("/effects/bond_strength_spread/weibull_modulus"));
  // Not listed: read from the first stage on, the side on which a stale tablet cannot arise.
  EXPECT_EQ(Stage::kFilling, FirstStageReading("/something_new"));
  EXPECT_EQ(Stage::kFilling, FirstStageReading("/effects/not_registered"));
}

TEST(StageSettings, TheOverlayKeepsTheTabletsStagesAndTakesTheRunsBondedStage) {
  const nlohmann::json tablet = {
      {"engine", {{"time_step_s", 2e-6}, {"bond", {{"E_b_Pa", 1e8}, {"radius_rule", "local"}}}}},
      {"sample", {{"particles", 300}}},
      {"diametral", {{"platen_speed_m_s", 1e-3}, {"max_dLD", 0.05}}},
      {"effects", {{"bond_strength_spread", {{"weibull_modulus", 3}}}}}};
  const nlohmann::json run = {{"engine", {{"time_step_s", 1e-6}, {"bond", {{"E_b_Pa", 3e8}}}}},
                              {"sample", {{"particles", 5000}}},
                              {"diametral", {{"platen_speed_m_s", 2e-3}}}};
  const nlohmann::json j = BondedScenario(tablet, run);
  // Stages 1-4 as the tablet was made ...
  EXPECT_EQ(2e-6, j["engine"]["time_step_s"].get<double>());
  EXPECT_EQ(300, j["sample"]["particles"].get<int>());
  // ... and the bonded stage wholly the run's: its settings, and the defaults of what it leaves out
  // (the tablet's radius rule, max_dLD and Weibull spread are not carried over).
  EXPECT_EQ(nlohmann::json({{"E_b_Pa", 3e8}}), j["engine"]["bond"]);
  EXPECT_EQ(nlohmann::json({{"platen_speed_m_s", 2e-3}}), j["diametral"]);
  EXPECT_FALSE(j.contains("effects"));
  // What a cached tablet is keyed by leaves the bonded stage out.
  const nlohmann::json key = WithoutBondedStageSettings(tablet);
  EXPECT_FALSE(key["engine"].contains("bond"));
  EXPECT_FALSE(key.contains("diametral"));
  EXPECT_FALSE(key.contains("effects"));
  EXPECT_EQ(tablet["sample"], key["sample"]);
}

// The stale-tablet bug: a second run on a cached tablet with other bond and platen settings must get
// its own settings, not those of the run that made the tablet.
TEST(BondedStage, ALaterRunOnACachedTabletUsesItsOwnBondAndPlatenSettings) {
  const std::string cache = ScratchPath("bonded_cache");
  const nlohmann::json first = shared::ProtocolScenario();
  const calibration::Tablet made = calibration::PrepareTablet(first, 7, cache);
  nlohmann::json second = first;
  ApplyOverride(second, "engine.bond.radius_rule=\"fixed\"");
  ApplyOverride(second, "engine.bond.radius_m=7e-6");
  ApplyOverride(second, "diametral.platen_speed_m_s=2e-3");
  const calibration::Tablet reused = calibration::PrepareTablet(second, 7, cache);
  EXPECT_EQ(made.checkpoint, reused.checkpoint) << "bond and platen settings must not key the tablet";

  const ProtocolResult r = RunBondedStage(reused.state, second);
  EXPECT_EQ(7e-6, r.diametral.formation.radius);
  EXPECT_EQ(2e-3, r.scenario["diametral"]["platen_speed_m_s"].get<double>());
  // The platens close at the run's speed: dL/D = v t / D from the seated gap, row after row.
  const double D = 2.0 * r.record.tablet_radius;
  ASSERT_FALSE(r.diametral.curve.empty());
  for (const CurveRow& row : r.diametral.curve) ExpectRelNear(2e-3 * row.time / D, row.dLD, 1e-9, "dL/D of a row");
  std::filesystem::remove_all(cache);
}

// The same through the command line, as the bug was found: `synth` on a tablet cached by an earlier
// `synth` with other bond settings.
TEST(BondedStage, SynthOnATabletCachedByAnotherRunUsesItsOwnBondRadius) {
  const std::string dir = ScratchPath("bonded_synth");
  std::filesystem::create_directories(dir);
  const std::string config = dir + "/scenario.json";
  std::ofstream(config) << shared::ProtocolScenario().dump();
  auto synth = [&](const std::string& out, const std::string& sets) {
    const std::string cmd = std::string(AGGLOFIT_BINARY) + " synth --Eb 220 --sigma-c 12 --replicates 1 --seed 7 --config " +
                            config + " --cache " + dir + "/tablets --out " + dir + "/" + out + " " + sets + " 2>/dev/null";
    EXPECT_EQ(0, std::system(cmd.c_str())) << cmd;
    std::ifstream in(dir + "/" + out + "/synth.json");
    return nlohmann::json::parse(in).at("replicates").at(0).at("summary");
  };
  const nlohmann::json first = synth("first", "");
  const nlohmann::json second =
      synth("second", "--set engine.bond.radius_rule=fixed --set engine.bond.radius_m=7e-6");
  EXPECT_EQ(1, std::distance(std::filesystem::directory_iterator(dir + "/tablets"), std::filesystem::directory_iterator{}))
      << "both runs share one cached tablet";
  EXPECT_NE(7.0, first.at("rb_um").get<double>());
  EXPECT_DOUBLE_EQ(7.0, second.at("rb_um").get<double>()) << "the second run's bond radius rule";
  std::filesystem::remove_all(dir);
}

// diametral.time_step_factor speeds up the loading only: the platens seat the tablet at the die
// stages' step, so the seating (its steps, its travel, the first row's load) is the same at any
// factor, and the loading then closes the platens at the run's speed with the longer step.
TEST(BondedStage, TheLoadingStepFactorLeavesTheSeatingAlone) {
  const ProtocolCheckpoint relaxed = ReadProtocolCheckpoint(CheckpointPath(shared::ProtocolRunDir(), Stage::kRelaxation));
  nlohmann::json run = shared::ProtocolScenario();
  run["diametral"]["max_dLD"] = 0.004;
  const ProtocolResult one = RunBondedStage(relaxed, run);
  run["diametral"]["time_step_factor"] = 2.0;
  const ProtocolResult two = RunBondedStage(relaxed, run);
  EXPECT_EQ(one.diametral.seating_steps, two.diametral.seating_steps);
  EXPECT_EQ(one.diametral.seating_travel_over_D, two.diametral.seating_travel_over_D);
  // A row spans output_every_dLD of travel: half as many steps of twice the length.
  ASSERT_GE(one.diametral.curve.size(), 2u);
  ASSERT_GE(two.diametral.curve.size(), 2u);
  const std::int64_t steps_one = one.diametral.curve[1].step - one.diametral.curve[0].step;
  const std::int64_t steps_two = two.diametral.curve[1].step - two.diametral.curve[0].step;
  EXPECT_LE(std::abs(2 * steps_two - steps_one), 1) << steps_one << " and " << steps_two << " steps per row";
  const double D = 2.0 * two.record.tablet_radius;
  for (const CurveRow& row : two.diametral.curve)
    ExpectRelNear(4e-3 * row.time / D, row.dLD, 1e-9, "dL/D of a row at factor 2");
}

// seating_min_contacts k: the platens seat only once each has touched k spheres at once (the most
// each touched is reported), and a k the tablet cannot offer stops the seating at its travel limit.
TEST(BondedStage, SeatingWaitsUntilEachPlatenTouchesTheSpheresAsked) {
  const ProtocolCheckpoint relaxed = ReadProtocolCheckpoint(CheckpointPath(shared::ProtocolRunDir(), Stage::kRelaxation));
  nlohmann::json run = shared::ProtocolScenario();
  run["diametral"]["max_dLD"] = 0.002;
  run["diametral"]["seating_min_contacts"] = 4;
  run["diametral"]["rigid_motion"] = "seating";  // pressed on 4 spheres, this tablet slides on them
  const ProtocolResult four = RunBondedStage(relaxed, run);
  EXPECT_GE(four.diametral.seating_spheres_top, 4);
  EXPECT_GE(four.diametral.seating_spheres_bottom, 4);
  EXPECT_LT(four.diametral.seating_spheres_top, static_cast<std::int64_t>(relaxed.state.particles.size()) / 4);
  // ... and backed off again: the test starts between (1 - tolerance) and 2x the preload
  // (sigma_1 = F / (pi R t) at diametral.seating_sigma1_Pa).
  const double preload = 5e3 * kPi * four.record.tablet_radius * four.record.tablet_thickness;
  for (const double f : {four.diametral.seated_force_top, four.diametral.seated_force_bottom}) {
    EXPECT_GE(f, 0.9 * preload);
    EXPECT_LE(f, 2.0 * preload);
  }
  run["diametral"]["seating_min_contacts"] = 100000;  // more spheres than the tablet has
  try {
    RunBondedStage(relaxed, run);
    ADD_FAILURE() << "a platen cannot touch 100,000 spheres of this tablet";
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("did not seat"), std::string::npos) << e.what();
  }
}

// rigid_motion "seating": a tablet still sliding on its platens once their forces are right is
// stopped there, as a hand would set it down. Given a slide that the platens' friction cannot stop
// within the seating's step limit (the friction decelerates the tablet by at most
// mu_w (F_top + F_bottom) / M, with each force under 10x the preload), the free tablet never seats,
// and the stopped one does.
TEST(BondedStage, TheSeatingStopsATabletStillSlidingOnItsPlatens) {
  ProtocolCheckpoint sliding = ReadProtocolCheckpoint(CheckpointPath(shared::ProtocolRunDir(), Stage::kRelaxation));
  nlohmann::json run = shared::ProtocolScenario();
  run["diametral"]["max_dLD"] = 0.002;
  run["diametral"]["seating_max_steps"] = 20000;
  const protocol::Scenario sc = protocol::ParseScenario(run);
  const double mu = sc.resolved["engine"]["contact"]["wall_friction"].get<double>();
  const double dt = sc.resolved["engine"]["time_step_s"].get<double>();
  const double preload = sc.diametral.seating_sigma1 * kPi * sliding.record.tablet_radius * sliding.record.tablet_thickness;
  const double mass = sliding.state.particles.TotalMass();
  const double slide = 2.0 * mu * 10.0 * preload / mass * dt * 20000.0;  // what friction could stop
  ASSERT_GT(slide, 0.0);
  for (std::size_t i = 0; i < sliding.state.particles.size(); ++i) sliding.state.particles.v(i) += Vec3(3.0 * slide, 0, 0);
  try {
    RunBondedStage(sliding, run);
    ADD_FAILURE() << "a tablet sliding at " << 3.0 * slide << " m/s across its platens seated on its own";
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("did not seat"), std::string::npos) << e.what();
  }
  run["diametral"]["rigid_motion"] = "seating";
  const ProtocolResult stopped = RunBondedStage(sliding, run);
  EXPECT_GE(stopped.diametral.seating_stops, 1);
  EXPECT_GT(stopped.diametral.curve.size(), 1u);
}

// seating_bonds "reference": the tablet is seated on the reference bonds, whatever the test's bonds.
// Two tests on bonds four times apart, each from its own reading of the checkpoint, seat alike (on
// their own bonds they do not), and the stiffer bonds then carry more. A third from a copy of the
// first's checkpoint reuses the seated state and gives the second's curve bit for bit. The tablet is
// handed over in equilibrium (its bonds keep the reference bonds' loads), so the platens' second
// seating leaves them where they were; and the bonds the seating broke (reference bonds made weaker
// than the test's, for that) stay broken.
TEST(BondedStage, OnReferenceBondsEveryTestStartsFromTheSameSeatedTablet) {
  const std::string path = CheckpointPath(shared::ProtocolRunDir(), Stage::kRelaxation);
  nlohmann::json run = shared::ProtocolScenario();
  run["diametral"]["max_dLD"] = 0.003;
  run["diametral"]["seating_min_contacts"] = 4;
  run["diametral"]["rigid_motion"] = "seating";
  nlohmann::json soft = run, stiff = run;
  soft["engine"]["bond"]["E_b_Pa"] = 100e6;
  stiff["engine"]["bond"]["E_b_Pa"] = 400e6;
  // On the test's bonds the seating follows them.
  const ProtocolResult soft_own = RunBondedStage(ReadProtocolCheckpoint(path), soft);
  const ProtocolResult stiff_own = RunBondedStage(ReadProtocolCheckpoint(path), stiff);
  EXPECT_NE(soft_own.diametral.seating_steps, stiff_own.diametral.seating_steps);

  for (nlohmann::json* j : {&soft, &stiff}) {
    (*j)["diametral"]["seating_bonds"] = "reference";
    (*j)["diametral"]["seating_reference_sigma_c_Pa"] = 8e6;
  }
  const ProtocolCheckpoint first = ReadProtocolCheckpoint(path);
  const ProtocolResult a = RunBondedStage(first, soft);
  const ProtocolResult b = RunBondedStage(ReadProtocolCheckpoint(path), stiff);
  const DiametralResult &da = a.diametral, &db = b.diametral;
  EXPECT_FALSE(da.seating_reused);
  EXPECT_FALSE(db.seating_reused);
  EXPECT_GT(da.seating_reference_steps, 0);
  EXPECT_EQ(da.seating_reference_steps, db.seating_reference_steps);
  EXPECT_EQ(da.seating_spheres_top, db.seating_spheres_top);
  EXPECT_EQ(da.seating_spheres_bottom, db.seating_spheres_bottom);
  EXPECT_GE(std::min(da.seating_spheres_top, da.seating_spheres_bottom), 4);
  ASSERT_FALSE(da.curve.empty());
  ASSERT_FALSE(db.curve.empty());
  EXPECT_GT(db.curve.back().sigma1, da.curve.back().sigma1) << "the test's own bonds carry the load";

  const ProtocolResult c = RunBondedStage(first, stiff);  // a copy: the seated state is shared
  const DiametralResult& dc = c.diametral;
  EXPECT_TRUE(dc.seating_reused);
  // In equilibrium, the tablet handed over leaves the platens where the reference seating left them,
  // whatever the test's bonds (re-formed stress-free, the platens closed by 1.3 % of D more on the
  // softer bonds than on the stiffer, a quarter of a mean radius).
  EXPECT_NEAR(da.seating_travel_over_D, db.seating_travel_over_D, 1e-3 * a.record.mean_radius / (2.0 * a.record.tablet_radius));
  EXPECT_EQ(db.seating_steps, dc.seating_steps + db.seating_reference_steps);
  ASSERT_EQ(db.curve.size(), dc.curve.size());
  for (std::size_t k = 0; k < db.curve.size(); ++k) {
    EXPECT_EQ(db.curve[k].sigma1, dc.curve[k].sigma1) << "row " << k;
    EXPECT_EQ(db.curve[k].bonds_broken, dc.curve[k].bonds_broken) << "row " << k;
  }

  // The test's bonds are the relaxed tablet's pairs, less those the seating broke.
  engine::Simulation plain(ParseScenario(stiff).engine.model, first.state);
  const std::size_t pairs = plain.FormBonds().bonds;
  EXPECT_EQ(pairs, db.formation.bonds);
  EXPECT_GT(db.seating_reference_bonds_broken, 0u);
  EXPECT_EQ(da.seating_reference_bonds_broken, db.seating_reference_bonds_broken);
  EXPECT_GE(db.seating_bonds_broken, db.seating_reference_bonds_broken);
  EXPECT_EQ(pairs, db.curve.front().bonds_intact + db.curve.front().bonds_broken);
}

// The diametral ETA counts the loading only: the seating's steps move dL/D not at all, and timing the
// travel from the stage's start put a 120,000-particle run's ETA at 13 h when 31 min were left.
TEST(BondedStage, TheDiametralEtaCountsFromTheSeatedGap) {
  const ProtocolCheckpoint relaxed = ReadProtocolCheckpoint(CheckpointPath(shared::ProtocolRunDir(), Stage::kRelaxation));
  nlohmann::json run = shared::ProtocolScenario();
  run["diametral"]["max_dLD"] = 0.012;  // ends at the limit, the end that the fraction predicts
  run["diametral"]["stop_fraction_of_peak"] = 0.0;
  struct Report {
    std::int64_t step, from;
    double fraction, eta_steps;
  };
  std::vector<Report> reports;
  ProtocolOptions opt;
  opt.progress_seconds = 0.0;
  opt.progress = [&](const ProgressInfo& p) {
    if (std::string(p.stage) == "diametral" && p.eta_seconds >= 0.0)
      reports.push_back({p.stage_steps, p.fraction_from_step, p.fraction, p.eta_seconds * p.steps_per_second});
  };
  const ProtocolResult r = RunBondedStage(relaxed, run, opt);
  ASSERT_GT(r.diametral.seating_steps, 0);
  const std::int64_t end = r.diametral.curve.back().step - relaxed.state.step;  // the stage ends on a row
  std::size_t checked = 0;
  for (const Report& q : reports) {
    EXPECT_EQ(r.diametral.seating_steps, q.from) << "the fraction counts from the seated gap";
    if (q.fraction < 0.2) continue;
    ++checked;
    const double left = static_cast<double>(end - q.step);
    EXPECT_NEAR(left, q.eta_steps, 0.1 * left + 64.0) << "at step " << q.step << " (fraction " << q.fraction << ") of " << end;
  }
  EXPECT_GE(checked, 8u);
}

// The peak's measures and snapshot are taken as the run passes its peak row (no state is kept for
// them): a second run that stops at that row ends in the state they describe.
TEST(BondedStage, ThePeakMeasuresAndSnapshotAreThoseOfTheTabletAtThePeakRow) {
  const ProtocolCheckpoint relaxed = ReadProtocolCheckpoint(CheckpointPath(shared::ProtocolRunDir(), Stage::kRelaxation));
  nlohmann::json run = shared::ProtocolScenario();
  const ProtocolResult plain = RunBondedStage(relaxed, run);
  EXPECT_TRUE(plain.diametral.peak.position.empty()) << "a snapshot only on request";
  ProtocolOptions keep;
  keep.peak_snapshot = true;
  const ProtocolResult full = RunBondedStage(relaxed, run, keep);
  const DiametralResult& d = full.diametral;
  ASSERT_LT(d.peak_row + 1, d.curve.size()) << "the run goes past its peak";
  const CurveRow& peak = d.curve[d.peak_row];
  ASSERT_LT(d.curve.back().bonds_intact, peak.bonds_intact) << "bonds break after the peak";
  EXPECT_EQ(plain.diametral.bond_forces_at_peak.ShearToTension(), d.bond_forces_at_peak.ShearToTension());

  // The same run stopped at the peak row.
  run["diametral"]["max_dLD"] = peak.dLD;
  State at_peak;
  keep.on_stage_end = [&](Stage stage, const Simulation& sim, const ProtocolRecord&) {
    if (stage == Stage::kDiametral) at_peak = sim.state();
  };
  const ProtocolResult stopped = RunBondedStage(relaxed, run, keep);
  ASSERT_EQ(d.peak_row + 1, stopped.diametral.curve.size());
  EXPECT_EQ(peak.step, at_peak.step);
  ASSERT_EQ(at_peak.particles.size(), d.peak.position.size());
  for (std::size_t i = 0; i < at_peak.particles.size(); ++i) {
    ASSERT_EQ(at_peak.particles.x(i), d.peak.position[i]) << "particle " << i;
    ASSERT_EQ(at_peak.particles.id[i], d.peak.id[i]) << "particle " << i;
  }
  EXPECT_EQ(at_peak.bonds.intact, d.peak.bond_intact);
  EXPECT_EQ(peak.bonds_intact, at_peak.bonds.CountIntact());
  EXPECT_EQ(BondShearToTensionRatio(at_peak.bonds), d.bond_forces_at_peak.ShearToTension());
  ASSERT_EQ(d.profile.size(), stopped.diametral.profile.size());
  for (std::size_t k = 0; k < d.profile.size(); ++k) EXPECT_EQ(stopped.diametral.profile[k].sigma_x, d.profile[k].sigma_x) << k;
}

TEST(BondedStage, RunsOnlyOnARelaxedTablet) {
  ProtocolCheckpoint compacted = ReadProtocolCheckpoint(CheckpointPath(shared::ProtocolRunDir(), Stage::kCompaction));
  try {
    RunBondedStage(std::move(compacted), shared::ProtocolScenario());
    FAIL() << "expected a ProtocolError";
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("relaxed tablet"), std::string::npos) << e.what();
  }
}

// A cached tablet this build cannot read (here: a format version from the future, as an older build
// reads a newer file) is made again instead of ending the run.
TEST(BondedStage, ACachedTabletThatCannotBeReadIsMadeAgain) {
  const std::string cache = ScratchPath("bonded_unreadable");
  const calibration::Tablet t = calibration::PrepareTablet(shared::ProtocolScenario(), 7, cache);
  {
    std::fstream f(t.checkpoint, std::ios::in | std::ios::out | std::ios::binary);
    const std::uint32_t future = engine::kCheckpointVersion + 1;
    f.seekp(16);
    f.write(reinterpret_cast<const char*>(&future), sizeof(future));
  }
  EXPECT_THROW(engine::LoadCheckpoint(t.checkpoint), engine::CheckpointError);
  const calibration::Tablet again = calibration::PrepareTablet(shared::ProtocolScenario(), 7, cache);
  EXPECT_EQ(t.checkpoint, again.checkpoint);
  EXPECT_NO_THROW(engine::LoadCheckpoint(again.checkpoint));
  EXPECT_EQ(t.state.state.particles.size(), again.state.state.particles.size()) << "the same packing, made again";
  std::filesystem::remove_all(cache);
}

// The record a checkpoint carries names its fields; a record written with positional arrays (the
// cached tablets of earlier versions) reads to the same values.
TEST(ProtocolRecord, NamedFieldsRoundTripAndPositionalRecordsStillRead) {
  ProtocolRecord r;
  r.completed = 4;
  r.die_wall = 0, r.floor_wall = 1, r.piston_wall = 2;
  r.compaction.push_back({Stage::kUnloading, 1200, 3.6e-3, 1.1e-3, 2.5e7, 0.21, 5.4});
  r.tablet_y_min = -1e-3, r.tablet_y_max = 2e-3;
  r.relaxation_ke_peak = 3e-9, r.relaxation_ke_end = 1e-11;
  const nlohmann::json named = r.ToJson();
  EXPECT_TRUE(named.at("walls").is_object());
  EXPECT_EQ("unloading", named.at("compaction_rows").at(0).at("stage").get<std::string>());
  nlohmann::json positional = named;
  positional["walls"] = {0, 1, 2};
  positional["compaction_rows"] = nlohmann::json::array({{2, 1200, 3.6e-3, 1.1e-3, 2.5e7, 0.21, 5.4}});
  positional["tablet_y_range_m"] = {-1e-3, 2e-3};
  positional["relaxation_ke_J"] = {3e-9, 1e-11};
  for (const char* k : {"tablet_y_min_m", "tablet_y_max_m", "relaxation_ke_peak_J", "relaxation_ke_end_J"}) positional.erase(k);
  for (const nlohmann::json& j : {named, positional}) {
    const ProtocolRecord back = ProtocolRecord::FromJson(j);
    EXPECT_EQ(2u, back.piston_wall);
    ASSERT_EQ(1u, back.compaction.size());
    EXPECT_EQ(Stage::kUnloading, back.compaction[0].stage);
    EXPECT_EQ(1200, back.compaction[0].step);
    EXPECT_EQ(2.5e7, back.compaction[0].sigma_z);
    EXPECT_EQ(5.4, back.compaction[0].coordination);
    EXPECT_EQ(-1e-3, back.tablet_y_min);
    EXPECT_EQ(2e-3, back.tablet_y_max);
    EXPECT_EQ(3e-9, back.relaxation_ke_peak);
    EXPECT_EQ(1e-11, back.relaxation_ke_end);
  }
}

}  // namespace
}  // namespace agglofit::testing
