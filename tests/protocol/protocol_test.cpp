// The five-stage protocol on a small, coarse tablet: stop conditions, conservation, bond formation,
// restarts, and the failures that must end a run with a message instead of a hang. Most tests read
// one shared run (fixture protocol_run).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <set>

#include <unistd.h>

#include "agglofit/engine/checkpoint.h"
#include "agglofit/engine/observables.h"
#include "agglofit/protocol/protocol.h"
#include "agglofit/protocol/tablet_measures.h"
#include "fixtures/shared_tablets.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::protocol;

nlohmann::json SmallTablet() { return shared::ProtocolScenario(); }

// A folder of this test process (ctest runs the tests of this file side by side).
struct StageSnapshot {
  std::size_t particles = 0;
  double mass = 0.0;
  State state;
};

struct FullRun {
  Scenario scenario;
  ProtocolResult result;  // the record and what the diametral stage measured
  std::map<Stage, StageSnapshot> at_end;
  std::string dir;        // its checkpoints
};

// The one uninterrupted run of SmallTablet() that the tests below share, made once per ctest run by
// the fixture protocol_run (fixtures/shared_tablets.h): the state after each stage from its
// checkpoints, the record from the last one, the diametral measures from the run's summary.
const FullRun& SharedRun() {
  static FullRun* run = [] {
    auto* r = new FullRun{ParseScenario(SmallTablet()), {}, {}, shared::ProtocolRunDir()};
    for (Stage s : {Stage::kFilling, Stage::kCompaction, Stage::kUnloading, Stage::kRelaxation, Stage::kDiametral}) {
      ProtocolCheckpoint ck = ReadProtocolCheckpoint(CheckpointPath(r->dir, s));
      if (s == Stage::kDiametral) r->result.record = ck.record;
      r->at_end[s] = {ck.state.particles.size(), ck.state.particles.TotalMass(), std::move(ck.state)};
    }
    const shared::DiametralSummary d = shared::ReadDiametralSummary(r->dir);
    r->result.diametral.curve = d.curve;
    r->result.diametral.peak_row = d.peak_row;
    r->result.diametral.formation.bonds = d.bonds_formed;
    r->result.diametral.bonds_broken = d.bonds_broken;
    r->result.diametral.seating_steps = d.seating_steps;
    r->result.diametral.seating_travel_over_D = d.seating_travel_over_D;
    return r;
  }();
  return *run;
}

double PistonStress(const State& s, const ProtocolRecord& rec) {
  return s.walls[rec.piston_wall].force.z() / (kPi * rec.die_radius * rec.die_radius);
}

TEST(TabletProtocol, CompactionStopsAtTheFirstStepAboveTheTarget) {
  const FullRun& r = SharedRun();
  const double target = r.scenario.compaction.sigma_z;
  EXPECT_GE(PistonStress(r.at_end.at(Stage::kCompaction).state, r.result.record), target);
  for (const CompactionRow& row : r.result.record.compaction) {
    if (row.stage != Stage::kCompaction || row.step == r.at_end.at(Stage::kCompaction).state.step) continue;
    EXPECT_LT(row.sigma_z, target) << "row at step " << row.step << " is above the target before the stop";
  }
  ExpectRelNear(target, r.result.record.sigma_z_reached, 0.2, "sigma_z at the stop (one step's overshoot)");
}

// The compaction's ETA (from its progress fraction and the rate since that fraction started) puts
// the stage's end within a quarter of the remaining steps once a fifth of the progress is reported
// (the log-stress fraction used before, timed from the stage's start, was off several-fold here).
TEST(TabletProtocol, TheCompactionsEtaPredictsItsEnd) {
  struct Report {
    std::int64_t step;
    double fraction;
    std::int64_t from;
    double eta_steps;
  };
  std::vector<Report> reports;
  ProtocolOptions opt;
  opt.last_stage = Stage::kCompaction;
  opt.progress_seconds = 0.0;
  opt.progress = [&](const ProgressInfo& p) {
    if (std::string(p.stage) == "compaction" && p.eta_seconds >= 0.0)
      reports.push_back({p.stage_steps, p.fraction, p.fraction_from_step, p.eta_seconds * p.steps_per_second});
  };
  const FullRun& r = SharedRun();
  RunProtocol(r.scenario, opt, ReadProtocolCheckpoint(CheckpointPath(r.dir, Stage::kFilling)));
  ASSERT_FALSE(reports.empty());
  const std::int64_t end = r.at_end.at(Stage::kCompaction).state.step - r.at_end.at(Stage::kFilling).state.step;
  std::size_t checked = 0;
  for (const Report& q : reports) {
    EXPECT_GT(q.from, 0) << "the fraction counts from after the approach";
    if (q.fraction < 0.2) continue;
    ++checked;
    const double left = static_cast<double>(end - q.step);
    EXPECT_NEAR(left, q.eta_steps, 0.25 * left + 64.0)
        << "at step " << q.step << " (fraction " << q.fraction << ") of " << end;
  }
  EXPECT_GT(checked, 10u);
}

TEST(TabletProtocol, UnloadingStopsAtTheFirstStepWithoutPistonForce) {
  const FullRun& r = SharedRun();
  const State& s = r.at_end.at(Stage::kUnloading).state;
  EXPECT_LE(s.walls[r.result.record.piston_wall].force.z(), 0.0);
  // Until then the piston was loaded (particles may still overlap it by less than their plastic
  // overlap, where the hysteretic law gives no force).
  std::size_t rows = 0;
  for (const CompactionRow& row : r.result.record.compaction)
    if (row.stage == Stage::kUnloading && row.step != s.step) {
      EXPECT_GT(row.sigma_z, 0.0) << "unloading went on after the force vanished, at step " << row.step;
      ++rows;
    }
  EXPECT_GT(rows, 0u);
  EXPECT_LE(r.result.record.compaction.back().sigma_z, 0.0);
}

TEST(TabletProtocol, RelaxationEndsFreeOfTheDieAndSettled) {
  const FullRun& r = SharedRun();
  const State& s = r.at_end.at(Stage::kRelaxation).state;
  for (const Wall& w : s.walls) EXPECT_FALSE(w.active) << w.name << " is still active after relaxation";
  const ProtocolRecord& rec = r.result.record;
  const RelaxationSpec& spec = r.scenario.relaxation;
  const double rms = MeasureInternalMotion(s).RmsSpeed();
  EXPECT_TRUE(rec.relaxation_ke_end <= spec.kinetic_energy_ratio * rec.relaxation_ke_peak ||
              rms <= spec.rms_speed_fraction * spec.die_release_speed)
      << "E_k " << rec.relaxation_ke_end << " of peak " << rec.relaxation_ke_peak << ", rms speed " << rms;
  // The tablet (its particles in contact) was placed at rest: its momentum is zero up to round-off.
  const std::vector<std::uint8_t> member = InContact(s);
  Vec3 momentum = Vec3::Zero();
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    if (member[i]) momentum += s.particles.m(i) * s.particles.v(i);
  EXPECT_LT(momentum.norm(), 1e-9 * s.particles.TotalMass() * 1e-3);
  // ... and it does not spin as a whole (a free tablet keeps the spin the die release gave it).
  EXPECT_LT(MeasureInternalMotion(s).spin.norm() * rec.tablet_radius, 1e-9 * 1e-3);
  // No particle is left outside the recorded tablet (escaped ones were removed), and the recorded
  // radius and thickness are reached by some sphere (they are extents, not estimates).
  double r_max = 0.0, z_lo = 1e300, z_hi = -1e300;
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    const Vec3 x = s.particles.x(i);
    const double r = s.particles.r(i);
    const double reach = std::hypot(x.x() - rec.tablet_centre.x(), x.y() - rec.tablet_centre.y()) + r;
    EXPECT_LE(reach, rec.tablet_radius * (1 + 1e-12)) << "particle " << s.particles.id[i] << " outside the radius";
    EXPECT_GE(x.y() - r, rec.tablet_y_min * (1 + 1e-12) - 1e-18);
    EXPECT_LE(x.y() + r, rec.tablet_y_max + 1e-18);
    r_max = std::max(r_max, reach);
    z_lo = std::min(z_lo, x.z() - r);
    z_hi = std::max(z_hi, x.z() + r);
  }
  // Some sphere reaches the recorded extents (they are not loose bounds).
  EXPECT_GE(r_max, rec.tablet_radius * (1 - 1e-12)) << "no sphere reaches the recorded radius";
  EXPECT_GE(z_hi - z_lo, rec.tablet_thickness * (1 - 1e-12)) << "no spheres span the recorded thickness";
  // Out of the die the tablet springs back, and only so far: its radius is at least the die's and its
  // thickness at least the piston's height when the piston force vanished, each by less than a
  // quarter (this loose 300-particle tablet, whose overlaps reach a large part of a radius, springs
  // back by 16 % and 20 %; a diameter for the radius would be twice the die's).
  EXPECT_GE(rec.tablet_radius, rec.die_radius);
  EXPECT_LE(rec.tablet_radius, 1.25 * rec.die_radius);
  const double piston_z = rec.compaction.back().piston_z;
  EXPECT_GE(rec.tablet_thickness, piston_z);
  EXPECT_LE(rec.tablet_thickness, 1.25 * piston_z);
}

TEST(TabletProtocol, DiametralStopsPastThePeakOrAtTheLimit) {
  const FullRun& r = SharedRun();
  const DiametralResult& d = r.result.diametral;
  ASSERT_FALSE(d.curve.empty());
  const CurveRow& last = d.curve.back();
  const double peak = d.curve[d.peak_row].sigma1;
  for (const CurveRow& row : d.curve) EXPECT_LE(row.sigma1, peak);
  // The stop rule of the README ("The protocol"): sigma_1 below 30 % of its peak so far, once dL/D has
  // passed 0.005 and 1 % of the bonds have broken, or dL/D at max_dLD (0.06 here). The stage ends at
  // the first row where it holds.
  const double formed = static_cast<double>(d.formation.bonds);
  double peak_so_far = 0.0;
  std::size_t first_stop = d.curve.size();
  for (std::size_t k = 0; k < d.curve.size() && first_stop == d.curve.size(); ++k) {
    const CurveRow& row = d.curve[k];
    peak_so_far = std::max(peak_so_far, row.sigma1);
    const bool dropped = row.sigma1 < 0.3 * peak_so_far && row.dLD >= 0.005 &&
                         static_cast<double>(row.bonds_broken) >= 0.01 * formed;
    if (dropped || row.dLD >= 0.06) first_stop = k;
  }
  EXPECT_EQ(first_stop, d.curve.size() - 1) << "stopped at dL/D " << last.dLD << " with sigma_1 " << last.sigma1
                                            << " (peak " << peak << ")";
  EXPECT_GT(peak, 0.0);
  // sigma_1 is Eq. 1, P / (pi R t), of the mean platen force, with R and t of the relaxed tablet
  // measured here from its spheres (largest reach from the axis, extent along z).
  const ProtocolRecord& rec = r.result.record;
  const Particles& p = r.at_end.at(Stage::kRelaxation).state.particles;
  double radius = 0.0, z_lo = 1e300, z_hi = -1e300;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 x = p.x(i);
    radius = std::max(radius, std::hypot(x.x() - rec.tablet_centre.x(), x.y() - rec.tablet_centre.y()) + p.r(i));
    z_lo = std::min(z_lo, x.z() - p.r(i));
    z_hi = std::max(z_hi, x.z() + p.r(i));
  }
  ExpectRelNear(0.5 * (last.force_top + last.force_bottom) / (kPi * radius * (z_hi - z_lo)), last.sigma1, 1e-12,
                "sigma_1 = P / (pi R t)");
  // dL/D grows at the closing speed of the platens over D (the stage measures it from the platen gap).
  ExpectRelNear(r.scenario.diametral.platen_speed * last.time / (2.0 * rec.tablet_radius), last.dLD, 1e-12, "dL/D");
}

TEST(TabletProtocol, TheCurveStartsFromTheSeatedPreload) {
  // Seating ends with both platens at the preload at least (1 - tolerance); the first curve row is
  // loaded at about the preload, and the seating closed the platens onto the tablet.
  const FullRun& r = SharedRun();
  const DiametralResult& d = r.result.diametral;
  const DiametralSpec& spec = r.scenario.diametral;
  ASSERT_FALSE(d.curve.empty());
  EXPECT_GE(d.seating_steps, spec.seating_confirm);
  EXPECT_GT(d.curve.front().sigma1, (1.0 - spec.seating_tolerance) * spec.seating_sigma1 * 0.5);
  EXPECT_LT(d.curve.front().sigma1, 0.5 * d.curve[d.peak_row].sigma1);
  EXPECT_GT(d.seating_travel_over_D, 0.0);
}

TEST(TabletProtocol, ADenseTabletStaysSeatedAndBalancedUpToThePeak) {
  // The small tablet compacted at 153 MPa (in-die porosity ~0.06): both platen forces agree within
  // 10 % before the peak (the tablet is not accelerated as a body), and sigma_1 never falls back by
  // more than 10 % of the peak before it (no dead travel: a sliding tablet's curve rises, falls
  // to zero, then loads). The loose 38 MPa tablet of the other tests is ten spheres across and too
  // rough for that (README, "Seating").
  nlohmann::json c = SmallTablet();
  c["compaction"]["sigma_z_Pa"] = 153e6;
  const ProtocolResult res = RunProtocol(ParseScenario(c), ProtocolOptions{});
  const DiametralResult& d = res.diametral;
  ASSERT_FALSE(d.curve.empty());
  const SeatingCheck check = CheckSeating(d.curve, d.peak_row);
  EXPECT_LT(check.force_imbalance, 0.1);
  EXPECT_LT(check.pre_peak_drop, 0.1);
  EXPECT_LE(check.load_lost, 0.5);
}

TEST(SeatingCheck, FindsTheForceDifferenceAndTheFallBeforeThePeak) {
  // sigma_1 rises to 0.3, falls back to 0.1 (a fall of 0.2 of the peak 1.0), then rises to the peak;
  // one row with sigma_1 >= 10 % of the peak has forces 1.2 and 0.8 (difference 0.4 of the mean 1).
  // Rows after the peak and rows below 10 % of it do not count.
  std::vector<CurveRow> c;
  auto row = [&](double sigma, double top, double bottom) {
    CurveRow r{};
    r.sigma1 = sigma;
    r.force_top = top;
    r.force_bottom = bottom;
    c.push_back(r);
  };
  row(0.05, 0.1, 0.0);  // 10x apart, but below 10 % of the peak
  row(0.3, 1.2, 0.8);
  row(0.1, 1.0, 1.0);
  row(1.0, 1.0, 1.0);
  row(0.2, 2.0, 0.0);  // after the peak
  const SeatingCheck s = CheckSeating(c, 3);
  EXPECT_NEAR(0.4, s.force_imbalance, 1e-12);
  EXPECT_NEAR(0.2, s.pre_peak_drop, 1e-12);
  EXPECT_NEAR(2.0 / 3.0, s.load_lost, 1e-12);  // 0.3 -> 0.1: two thirds of the load taken
  EXPECT_FALSE(s.Passed());
}

TEST(SeatingCheck, AnEarlySlideLosesTheLoadThoughItsFallIsSmallAgainstThePeak) {
  // The slide of a tablet that lost its seat early: sigma_1 rises to 0.04 of the peak, falls to
  // 0.002, loads to the peak. The fall is 3.8 % of the peak (within the 10 % tolerance), but 95 % of
  // the load taken. A first row below 2 % of the peak falling to zero does not count.
  std::vector<CurveRow> c;
  for (double sigma : {0.015, 0.0, 0.04, 0.002, 0.5, 1.0}) {
    CurveRow r{};
    r.sigma1 = sigma;
    r.force_top = r.force_bottom = sigma;
    c.push_back(r);
  }
  const SeatingCheck s = CheckSeating(c, 5);
  EXPECT_NEAR(0.038, s.pre_peak_drop, 1e-12);
  EXPECT_NEAR(0.95, s.load_lost, 1e-12);
  EXPECT_FALSE(s.Passed());
  // Below twice the seating preload the fall is the settling under it, not a lost seat: with a
  // preload of 0.025 the load is counted from 0.05 on, after the fall.
  EXPECT_NEAR(0.0, CheckSeating(c, 5, 0.025).load_lost, 1e-12);
  c[3].sigma1 = c[3].force_top = c[3].force_bottom = 0.03;  // a fall of a quarter of the load: seated
  EXPECT_NEAR(0.25, CheckSeating(c, 5).load_lost, 1e-12);
  EXPECT_TRUE(CheckSeating(c, 5).Passed());
}

TEST(TabletProtocol, ParticlesAndMassAreConservedUntilTheEscapedOnesAreRemoved) {
  const FullRun& r = SharedRun();
  const std::size_t n = r.scenario.sample.particles;
  const double density = r.scenario.engine.material.Density();
  const double mass = density * r.result.record.solid_volume;
  for (Stage s : {Stage::kFilling, Stage::kCompaction, Stage::kUnloading}) {
    EXPECT_EQ(r.at_end.at(s).particles, n) << StageName(s);
    ExpectRelNear(mass, r.at_end.at(s).mass, 1e-12, std::string("mass after ") + StageName(s));
  }
  const std::size_t removed = r.result.record.removed_particles;
  EXPECT_EQ(r.at_end.at(Stage::kRelaxation).particles, n - removed);
  EXPECT_EQ(r.at_end.at(Stage::kDiametral).particles, n - removed);
  ExpectRelNear(r.at_end.at(Stage::kRelaxation).mass, r.at_end.at(Stage::kDiametral).mass, 1e-12,
                "mass during diametral compression");
}

TEST(TabletProtocol, NoRelaxedParticleHangsFromTheTabletByASingleContact) {
  const FullRun& r = SharedRun();
  // Brute force over all pairs: contacts per particle of the relaxed tablet.
  const Particles& p = r.at_end.at(Stage::kRelaxation).state.particles;
  std::vector<int> contacts(p.size(), 0);
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j)
      if ((p.x(i) - p.x(j)).norm() < p.r(i) + p.r(j)) ++contacts[i], ++contacts[j];
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_NE(contacts[i], 1) << "particle id " << p.id[i];
  EXPECT_LE(r.result.record.dangling_removed, r.result.record.removed_particles);
}

TEST(TabletProtocol, BondsFormBetweenTheOverlappingPairsOnlyAndNeverReform) {
  const FullRun& r = SharedRun();
  // Brute force over all pairs of the relaxed tablet: the pairs that overlap, by particle id.
  const Particles& p = r.at_end.at(Stage::kRelaxation).state.particles;
  std::set<std::pair<std::int64_t, std::int64_t>> overlapping;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j)
      if ((p.x(i) - p.x(j)).norm() < p.r(i) + p.r(j))
        overlapping.insert(std::minmax(p.id[i], p.id[j]));
  const State& end = r.at_end.at(Stage::kDiametral).state;
  std::set<std::pair<std::int64_t, std::int64_t>> bonded;
  for (std::size_t k = 0; k < end.bonds.size(); ++k)
    bonded.insert(std::minmax(end.particles.id[end.bonds.first[k]], end.particles.id[end.bonds.second[k]]));
  EXPECT_EQ(bonded.size(), end.bonds.size()) << "a pair has two bonds";
  EXPECT_EQ(bonded, overlapping);
  const DiametralResult& d = r.result.diametral;
  EXPECT_EQ(d.formation.bonds, overlapping.size());
  for (std::size_t k = 1; k < d.curve.size(); ++k) {
    EXPECT_LE(d.curve[k].bonds_intact, d.curve[k - 1].bonds_intact) << "a broken bond re-formed";
    EXPECT_EQ(d.curve[k].bonds_intact + d.curve[k].bonds_broken, d.formation.bonds);
  }
  EXPECT_EQ(end.bonds.breaks.size(), d.bonds_broken) << "every break is logged once";
}

class TabletProtocolRestart : public ::testing::TestWithParam<Stage> {};

TEST_P(TabletProtocolRestart, FromTheCheckpointGivesTheSameCurveBitForBit) {
  const FullRun& r = SharedRun();
  const std::vector<CurveRow>& ref = r.result.diametral.curve;
  const Stage s = GetParam();
  ProtocolCheckpoint ck = ReadProtocolCheckpoint(CheckpointPath(r.dir, s));
  EXPECT_EQ(ck.record.completed, static_cast<int>(s) + 1);
  const ProtocolResult again = RunProtocol(r.scenario, ProtocolOptions{}, std::move(ck));
  ASSERT_EQ(again.diametral.curve.size(), ref.size()) << "from " << StageName(s);
  EXPECT_EQ(0, std::memcmp(again.diametral.curve.data(), ref.data(), ref.size() * sizeof(CurveRow)))
      << "the curve differs when restarting after " << StageName(s);
  EXPECT_EQ(again.record.porosity_in_die, r.result.record.porosity_in_die);
}

INSTANTIATE_TEST_SUITE_P(EveryCheckpoint, TabletProtocolRestart,
                         ::testing::Values(Stage::kFilling, Stage::kCompaction, Stage::kUnloading, Stage::kRelaxation),
                         [](const ::testing::TestParamInfo<Stage>& info) { return std::string(StageName(info.param)); });

TEST(TabletProtocol, ResumingRefusesChangesToStagesAlreadyRun) {
  const FullRun& r = SharedRun();
  nlohmann::json changed = r.scenario.resolved;
  changed["compaction"]["sigma_z_Pa"] = 76e6;
  EXPECT_THROW(CheckResumable(r.scenario.resolved, 2, changed), ProtocolError);  // after compaction
  EXPECT_NO_THROW(CheckResumable(r.scenario.resolved, 1, changed));             // after filling only
  nlohmann::json bonds = r.scenario.resolved;
  bonds["engine"]["bond"]["E_b_Pa"] = 400e6;
  bonds["diametral"]["platen_speed_m_s"] = 1e-3;
  EXPECT_NO_THROW(CheckResumable(r.scenario.resolved, 4, bonds));
  EXPECT_THROW(CheckResumable(r.scenario.resolved, 5, bonds), ProtocolError);  // nothing left to run
  // A difference that adds or removes a whole object is judged by its members: effects of the bonded
  // stage added to a tablet made without any may follow the relaxation; a removed compaction may not.
  nlohmann::json effects = r.scenario.resolved;
  ASSERT_FALSE(effects.contains("effects"));
  effects["effects"] = {{"bond_strength_spread", {{"enabled", true}, {"weibull_modulus", 5.0}}}};
  EXPECT_NO_THROW(CheckResumable(r.scenario.resolved, 4, effects));
  EXPECT_NO_THROW(CheckResumable(effects, 4, r.scenario.resolved));
  nlohmann::json no_compaction = r.scenario.resolved;
  no_compaction.erase("compaction");
  EXPECT_THROW(CheckResumable(r.scenario.resolved, 4, no_compaction), ProtocolError);
  EXPECT_NO_THROW(CheckResumable(r.scenario.resolved, 1, no_compaction));
  try {
    CheckResumable(r.scenario.resolved, 4, changed);
    FAIL() << "no error";
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("$.compaction.sigma_z_Pa"), std::string::npos) << e.what();
  }
}

// A protocol checkpoint whose record or scenario disagrees with its state, written by the writer (so
// the checksum is valid): the shared run's relaxation checkpoint with one metadata field altered.
// ReadProtocolCheckpoint must refuse it, naming the file and the field.
std::string ProtocolCheckpointErrorWith(const std::function<void(nlohmann::json&)>& alter) {
  LoadedCheckpoint c = LoadCheckpoint(CheckpointPath(SharedRun().dir, Stage::kRelaxation));
  nlohmann::json meta = nlohmann::json::parse(c.metadata);
  alter(meta);
  const std::string path = ScratchPath("protocol_altered") + ".ckpt";
  SaveCheckpoint(path, c.state, meta.dump());
  std::string error;
  try {
    ReadProtocolCheckpoint(path);
  } catch (const ProtocolError& e) {
    error = e.what();
  }
  std::filesystem::remove(path);
  EXPECT_NE(std::string::npos, error.find(path)) << "the file is not named in: " << error;
  return error;
}

TEST(ProtocolCheckpoint, ARecordInconsistentWithItsStateIsRefusedNamingTheField) {
  // completed = -1 indexed the stage names before the first stage.
  EXPECT_NE(std::string::npos, ProtocolCheckpointErrorWith([](nlohmann::json& m) { m["record"]["completed"] = -1; })
                                   .find("'completed'"));
  EXPECT_NE(std::string::npos, ProtocolCheckpointErrorWith([](nlohmann::json& m) { m["record"]["completed"] = 6; })
                                   .find("'completed'"));
  EXPECT_NE(std::string::npos, ProtocolCheckpointErrorWith([](nlohmann::json& m) { m["record"]["walls"]["die"] = 17; })
                                   .find("'walls.die'"));
  // The shared run made 300 particles; a scenario saying 5,000 over them is not this state's.
  const std::string more = ProtocolCheckpointErrorWith([](nlohmann::json& m) { m["scenario"]["sample"]["particles"] = 5000; });
  EXPECT_NE(std::string::npos, more.find("'scenario.sample.particles'")) << more;
  EXPECT_NE(std::string::npos, more.find("5000")) << more;
  const std::string stage = ProtocolCheckpointErrorWith([](nlohmann::json& m) {
    m["record"]["compaction_rows"][0] = {9, 0, 0.0, 0.0, 0.0, 0.0, 0.0};  // a positional row of stage 9
  });
  EXPECT_NE(std::string::npos, stage.find("stage 9")) << stage;
}

TEST(ProtocolCheckpoint, TheUnalteredCheckpointReads) {
  const std::string path = CheckpointPath(SharedRun().dir, Stage::kRelaxation);
  const ProtocolCheckpoint c = ReadProtocolCheckpoint(path);
  EXPECT_EQ(4, c.record.completed);
  EXPECT_EQ(300u, c.state.particles.size() + c.record.removed_particles);
}

TEST(TabletProtocol, SettlingLeavesABedAtRestOnTheFloorUnderThePistonAndTheEnginesGravity) {
  // sample.settle (the paper's filling): the powder inserted at solid fraction 0.3 falls onto the
  // floor and comes to rest. At rest the floor and the die wall's friction carry the bed's weight
  // m g (Newton), the piston is placed on the bed, touching nothing yet, and the compaction runs
  // under the engine's gravity again (9.81 / 1e6 m/s^2).
  const double g = 0.1;  // [m/s^2]
  nlohmann::json c = SmallTablet();
  c["sample"]["settle"] = {{"gravity_m_s2", g}};
  ProtocolOptions opt;
  opt.last_stage = Stage::kFilling;
  double gravity = 0.0, top = 0.0, piston = 0.0, fill = 0.0, weight = 0.0, carried = 0.0, piston_force = 1.0, speed2 = 0.0;
  opt.on_stage_end = [&](Stage, const Simulation& sim, const ProtocolRecord& rec) {
    gravity = sim.model().gravity.z();
    const State& s = sim.state();
    const Particles& p = s.particles;
    double mass = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      top = std::max(top, p.x(i).z() + p.r(i));
      speed2 += p.m(i) * p.v(i).squaredNorm();
      mass += p.m(i);
    }
    speed2 /= mass;
    weight = mass * g;
    // The particles' forces on the floor and the die in the last settling step (along -z: down).
    carried = -(s.walls[rec.floor_wall].force.z() + s.walls[rec.die_wall].force.z());
    piston_force = s.walls[rec.piston_wall].force.norm();
    piston = s.walls[rec.piston_wall].point.z();
    fill = rec.fill_height;
  };
  RunProtocol(ParseScenario(c), opt);
  ExpectRelNear(-9.81e-6, gravity, 1e-12, "the engine's gravity after settling");
  ExpectRelNear(weight, carried, 0.05, "floor and die wall carry the settled bed's weight");
  EXPECT_DOUBLE_EQ(top, piston) << "the piston rests on the top of the bed";
  EXPECT_EQ(piston_force, 0.0) << "the piston touched the bed while it settled";
  EXPECT_LT(top, fill) << "the bed lies below the top of the insertion";
  // At rest: the rms speed is far below the speed of the fall, sqrt(2 g h) over the ~0.2 mm drop.
  EXPECT_LT(std::sqrt(speed2), 0.1 * std::sqrt(2.0 * g * 2e-4));
}

// Expects RunProtocol to fail with a message containing `text`, keeping the checkpoints before.
void ExpectFailure(nlohmann::json config, const std::string& text, Stage kept) {
  const std::string dir = ScratchPath("protocol_fail");
  std::filesystem::remove_all(dir);
  ProtocolOptions opt;
  opt.checkpoint_dir = dir;
  try {
    RunProtocol(ParseScenario(config), opt);
    FAIL() << "no error; expected one containing '" << text << "'";
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
  EXPECT_TRUE(std::filesystem::exists(CheckpointPath(dir, kept))) << "checkpoint " << StageName(kept) << " lost";
}

TEST(TabletProtocol, UnreachablePressureEndsTheRunWithAMessage) {
  nlohmann::json c = SmallTablet();
  c["compaction"]["sigma_z_Pa"] = 1e12;  // far beyond what the contacts can carry
  c["compaction"]["max_steps"] = 400000;
  ExpectFailure(c, "compaction", Stage::kFilling);
}

TEST(TabletProtocol, RelaxationThatNeverSettlesEndsTheRunWithAMessage) {
  nlohmann::json c = SmallTablet();
  c["relaxation"] = {{"kinetic_energy_ratio", 1e-14}, {"rms_speed_fraction", 0}, {"min_steps", 0}, {"max_steps", 3000}};
  ExpectFailure(c, "did not settle", Stage::kUnloading);
}

// A stop asked from outside (ProtocolOptions::stop, asked every 32 steps of a stage) ends the run
// with Interrupted, not a ProtocolError, at the step it said so; the checkpoints before it stay.
TEST(TabletProtocol, AStopRequestEndsTheRunWithInterruptedAtThatStep) {
  const std::string dir = ScratchPath("protocol_stop");
  std::filesystem::remove_all(dir);
  ProtocolOptions opt;
  opt.checkpoint_dir = dir;
  int asked = 0;
  opt.stop = [&] { return ++asked == 3; };  // asked at steps 0, 32 and 64 of the compaction (filling takes none)
  try {
    RunProtocol(ParseScenario(SmallTablet()), opt);
    FAIL() << "no error";
  } catch (const Interrupted& e) {
    EXPECT_STREQ(e.what(), "compaction: interrupted at step 64 of the stage");
  }
  EXPECT_EQ(asked, 3);
  EXPECT_TRUE(std::filesystem::exists(CheckpointPath(dir, Stage::kFilling)));
  EXPECT_FALSE(std::filesystem::exists(CheckpointPath(dir, Stage::kCompaction)));
  std::filesystem::remove_all(dir);
}

TEST(TabletProtocol, PlatensThatNeverTouchEndTheRunWithAMessage) {
  // A relaxed tablet whose recorded extent along y is 1 mm too wide on each side: the platens start
  // there and close by max_dLD x D (< 1 mm) without reaching it.
  const FullRun& r = SharedRun();
  ProtocolCheckpoint ck = ReadProtocolCheckpoint(CheckpointPath(r.dir, Stage::kRelaxation));
  ck.record.tablet_y_min -= 1e-3;
  ck.record.tablet_y_max += 1e-3;
  try {
    RunProtocol(r.scenario, ProtocolOptions{}, std::move(ck));
    FAIL() << "no error";
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("never touched"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace agglofit::testing
