#include "agglofit/protocol/protocol.h"

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "agglofit/engine/checkpoint.h"
#include "agglofit/protocol/stage_settings.h"
#include "stages.h"

namespace agglofit::protocol {

using namespace agglofit::engine;

namespace {

constexpr const char* kFormat = "agglofit-protocol-1";
constexpr const char* kStageNames[kStageCount] = {"filling", "compaction", "unloading", "relaxation", "diametral"};

nlohmann::json VecJson(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
Vec3 JsonVec(const nlohmann::json& j) { return Vec3(j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()); }

std::vector<std::unique_ptr<detail::StageRunner>> Stages() {
  std::vector<std::unique_ptr<detail::StageRunner>> s;
  s.push_back(detail::MakeFilling());
  s.push_back(detail::MakeCompaction());
  s.push_back(detail::MakeUnloading());
  s.push_back(detail::MakeRelaxation());
  s.push_back(detail::MakeDiametral());
  return s;
}

}  // namespace

const char* StageName(Stage s) { return kStageNames[static_cast<int>(s)]; }

namespace {

Stage StageAt(int index) {
  if (index < 0 || index >= kStageCount)
    throw ProtocolError("stage " + std::to_string(index) + " in a protocol record; expected 0 to " + std::to_string(kStageCount - 1));
  return static_cast<Stage>(index);
}

}  // namespace

Stage StageNamed(const std::string& name) {
  for (int k = 0; k < kStageCount; ++k)
    if (name == kStageNames[k]) return static_cast<Stage>(k);
  throw ProtocolError("unknown stage '" + ExcerptText(name) + "' in a protocol record");
}

std::string CheckpointPath(const std::string& dir, Stage s) {
  return dir + "/" + std::to_string(static_cast<int>(s) + 1) + "_" + StageName(s) + ".ckpt";
}

nlohmann::json ProtocolRecord::ToJson() const {
  nlohmann::json j;
  j["completed"] = completed;
  j["stages"] = nlohmann::json::array();
  for (const StageRecord& s : stages) {
    nlohmann::json threads = nlohmann::json::object();
    for (const auto& [team, team_steps] : s.steps_on_threads) threads[std::to_string(team)] = team_steps;
    j["stages"].push_back({{"name", s.name}, {"steps", s.steps}, {"wall_seconds", s.wall_seconds}, {"stop", s.stop},
                           {"steps_on_threads", threads}});
  }
  j["die_radius_m"] = die_radius;
  j["fill_height_m"] = fill_height;
  j["solid_volume_m3"] = solid_volume;
  j["mean_radius_m"] = mean_radius;
  j["walls"] = {{"die", die_wall}, {"floor", floor_wall}, {"piston", piston_wall}};
  nlohmann::json rows = nlohmann::json::array();
  for (const CompactionRow& r : compaction)
    rows.push_back({{"stage", StageName(r.stage)}, {"step", r.step}, {"time_s", r.time}, {"piston_z_m", r.piston_z},
                    {"sigma_z_Pa", r.sigma_z}, {"porosity", r.porosity}, {"coordination", r.coordination}});
  j["compaction_rows"] = std::move(rows);
  j["sigma_z_reached_Pa"] = sigma_z_reached;
  j["porosity_in_die"] = porosity_in_die;
  j["coordination_in_die"] = coordination_in_die;
  j["porosity_unloaded"] = porosity_unloaded;
  j["porosity_in_die_occupied"] = porosity_in_die_occupied;
  j["contacts_in_die"] = contacts_in_die;
  j["deep_contacts_in_die"] = deep_contacts_in_die;
  j["max_overlap_over_radius_in_die"] = max_overlap_over_radius_in_die;
  j["tablet_radius_m"] = tablet_radius;
  j["tablet_thickness_m"] = tablet_thickness;
  j["tablet_y_min_m"] = tablet_y_min;
  j["tablet_y_max_m"] = tablet_y_max;
  j["tablet_centre_m"] = VecJson(tablet_centre);
  j["coordination_relaxed"] = coordination_relaxed;
  j["relaxation_ke_peak_J"] = relaxation_ke_peak;
  j["relaxation_ke_end_J"] = relaxation_ke_end;
  j["relaxation_drift_speed_m_s"] = relaxation_drift_speed;
  j["relaxation_spin_rad_s"] = relaxation_spin;
  j["removed_particles"] = removed_particles;
  j["dangling_removed"] = dangling_removed;
  return j;
}

ProtocolRecord ProtocolRecord::FromJson(const nlohmann::json& j) {
  ProtocolRecord r;
  r.completed = j.at("completed").get<int>();
  for (const auto& s : j.at("stages")) {
    StageRecord& stage = r.stages.emplace_back();
    stage.name = s.at("name").get<std::string>();
    stage.steps = s.at("steps").get<std::int64_t>();
    stage.wall_seconds = s.at("wall_seconds").get<double>();
    stage.stop = s.at("stop").get<std::string>();
    if (s.contains("steps_on_threads"))  // not in checkpoints of earlier versions
      for (const auto& [team, steps] : s.at("steps_on_threads").items())
        stage.steps_on_threads[std::stoi(team)] = steps.get<std::int64_t>();
  }
  r.die_radius = j.at("die_radius_m").get<double>();
  r.fill_height = j.at("fill_height_m").get<double>();
  r.solid_volume = j.at("solid_volume_m3").get<double>();
  r.mean_radius = j.at("mean_radius_m").get<double>();
  // Records written before the fields had names hold positional arrays (cached tablets stay readable).
  const nlohmann::json& walls = j.at("walls");
  const bool named = walls.is_object();
  r.die_wall = (named ? walls.at("die") : walls.at(0)).get<std::size_t>();
  r.floor_wall = (named ? walls.at("floor") : walls.at(1)).get<std::size_t>();
  r.piston_wall = (named ? walls.at("piston") : walls.at(2)).get<std::size_t>();
  for (const auto& a : j.at("compaction_rows")) {
    if (a.is_object()) {
      r.compaction.push_back({StageNamed(a.at("stage").get<std::string>()), a.at("step").get<std::int64_t>(),
                              a.at("time_s").get<double>(), a.at("piston_z_m").get<double>(), a.at("sigma_z_Pa").get<double>(),
                              a.at("porosity").get<double>(), a.at("coordination").get<double>()});
    } else {
      r.compaction.push_back({StageAt(a.at(0).get<int>()), a.at(1).get<std::int64_t>(), a.at(2).get<double>(),
                              a.at(3).get<double>(), a.at(4).get<double>(), a.at(5).get<double>(), a.at(6).get<double>()});
    }
  }
  r.sigma_z_reached = j.at("sigma_z_reached_Pa").get<double>();
  r.porosity_in_die = j.at("porosity_in_die").get<double>();
  r.coordination_in_die = j.at("coordination_in_die").get<double>();
  r.porosity_unloaded = j.at("porosity_unloaded").get<double>();
  r.porosity_in_die_occupied = j.value("porosity_in_die_occupied", 0.0);
  r.contacts_in_die = j.value("contacts_in_die", std::size_t{0});
  r.deep_contacts_in_die = j.value("deep_contacts_in_die", std::size_t{0});
  r.max_overlap_over_radius_in_die = j.value("max_overlap_over_radius_in_die", 0.0);
  r.tablet_radius = j.at("tablet_radius_m").get<double>();
  r.tablet_thickness = j.at("tablet_thickness_m").get<double>();
  r.tablet_y_min = j.contains("tablet_y_min_m") ? j.at("tablet_y_min_m").get<double>() : j.at("tablet_y_range_m").at(0).get<double>();
  r.tablet_y_max = j.contains("tablet_y_max_m") ? j.at("tablet_y_max_m").get<double>() : j.at("tablet_y_range_m").at(1).get<double>();
  r.tablet_centre = JsonVec(j.at("tablet_centre_m"));
  r.coordination_relaxed = j.at("coordination_relaxed").get<double>();
  r.relaxation_ke_peak = j.contains("relaxation_ke_peak_J") ? j.at("relaxation_ke_peak_J").get<double>() : j.at("relaxation_ke_J").at(0).get<double>();
  r.relaxation_ke_end = j.contains("relaxation_ke_end_J") ? j.at("relaxation_ke_end_J").get<double>() : j.at("relaxation_ke_J").at(1).get<double>();
  r.relaxation_drift_speed = j.at("relaxation_drift_speed_m_s").get<double>();
  r.relaxation_spin = j.value("relaxation_spin_rad_s", 0.0);
  r.removed_particles = j.at("removed_particles").get<std::size_t>();
  r.dangling_removed = j.value("dangling_removed", std::size_t{0});
  return r;
}

namespace {

// The record and the scenario against the state they travel with: the stage count in range, the
// walls it names present, and the particles the scenario made all there or counted as removed.
void CheckRecordMatchesState(const std::string& path, const ProtocolCheckpoint& c) {
  const ProtocolRecord& r = c.record;
  auto fail = [&path](const std::string& field, const std::string& what) {
    throw ProtocolError(path + ": field '" + field + "' of the protocol record: " + what + " (file damaged or not written by agglofit)");
  };
  if (r.completed < 1 || r.completed > kStageCount)
    fail("completed", "got " + std::to_string(r.completed) + "; expected 1 to " + std::to_string(kStageCount) + " stages done");
  const std::size_t walls = c.state.walls.size();
  const std::pair<const char*, std::size_t> named[] = {{"walls.die", r.die_wall}, {"walls.floor", r.floor_wall}, {"walls.piston", r.piston_wall}};
  for (const auto& [field, index] : named)
    if (index >= walls) fail(field, "wall " + std::to_string(index) + "; the state has " + std::to_string(walls) + " walls");
  for (std::size_t k = 0; k < r.compaction.size(); ++k)
    if (r.compaction[k].stage != Stage::kCompaction && r.compaction[k].stage != Stage::kUnloading)
      fail("compaction_rows[" + std::to_string(k) + "].stage", "got stage " + std::to_string(static_cast<int>(r.compaction[k].stage)) +
                                                                "; expected compaction or unloading");
  const nlohmann::json* particles = nullptr;
  if (c.scenario.is_object() && c.scenario.contains("sample") && c.scenario["sample"].is_object() &&
      c.scenario["sample"].contains("particles"))
    particles = &c.scenario["sample"]["particles"];
  if (!particles || !particles->is_number_unsigned())
    fail("scenario.sample.particles", "missing or not a count; expected the particle count of the run");
  const auto made = particles->get<std::uint64_t>(), here = static_cast<std::uint64_t>(c.state.particles.size());
  if (here > made || made - here != r.removed_particles)
    fail("scenario.sample.particles", "the scenario made " + std::to_string(made) + " particles and " +
                                          std::to_string(r.removed_particles) + " were removed, but the state holds " +
                                          std::to_string(here));
}

}  // namespace

ProtocolCheckpoint ReadProtocolCheckpoint(const std::string& path) {
  LoadedCheckpoint loaded = LoadCheckpoint(path);
  ProtocolCheckpoint c;
  nlohmann::json meta;
  try {
    meta = ParseJson(loaded.metadata, path + " (metadata)");
  } catch (const ConfigError& e) {
    throw ProtocolError(std::string("the checkpoint's protocol record is unreadable: ") + e.what());
  }
  if (!meta.is_object() || !meta.contains("format") || meta.at("format") != kFormat)
    throw ProtocolError(path + ": not a checkpoint of the tablet protocol");
  try {
    c.scenario = meta.at("scenario");
    c.record = ProtocolRecord::FromJson(meta.at("record"));
  } catch (const nlohmann::json::exception& e) {
    throw ProtocolError(path + ": the checkpoint's protocol record is unreadable (" + ExcerptText(e.what()) + ")");
  } catch (const ProtocolError& e) {
    throw ProtocolError(path + ": the checkpoint's protocol record is unreadable (" + ExcerptText(e.what()) + ")");
  }
  c.state = std::move(loaded.state);
  CheckRecordMatchesState(path, c);
  return c;
}

namespace {

// The first stage reading anything of `value` at `pointer`. A difference may add or remove a whole
// object (e.g. "effects" on a tablet made without any): then its members decide, each by the table.
int FirstStageReadingAny(const nlohmann::json::json_pointer& pointer, const nlohmann::json& value) {
  if (!value.is_object() || value.empty()) return static_cast<int>(FirstStageReading(pointer.to_string()));
  int first = kStageCount;
  for (auto it = value.begin(); it != value.end(); ++it) first = std::min(first, FirstStageReadingAny(pointer / it.key(), it.value()));
  return first;
}

}  // namespace

void CheckResumable(const nlohmann::json& from, int completed, const nlohmann::json& scenario) {
  if (completed >= kStageCount) throw ProtocolError("the checkpoint is after the last stage: there is nothing left to run");
  std::string conflicts;
  for (const auto& op : nlohmann::json::diff(from, scenario)) {
    const std::string pointer = op.at("path").get<std::string>();
    const nlohmann::json::json_pointer ptr(pointer);
    // The table decides, or the members of a whole object that one side has and the other lacks (an
    // element appended to an array has the path ".../-", on neither side: the table decides).
    int first = static_cast<int>(FirstStageReading(pointer));
    for (const nlohmann::json* side : {&from, &scenario})
      if (side->contains(ptr) && side->at(ptr).is_object()) first = FirstStageReadingAny(ptr, side->at(ptr));
    if (first >= completed) continue;  // not read yet
    std::string path = "$" + pointer;
    for (char& ch : path) if (ch == '/') ch = '.';
    conflicts += "\n  " + path + ": " + (from.contains(ptr) ? Excerpt(from.at(ptr)) : "(absent)") + " in the checkpoint, " +
                 (scenario.contains(ptr) ? Excerpt(scenario.at(ptr)) : "(absent)") + " now";
  }
  if (!conflicts.empty())
    throw ProtocolError("the checkpoint is after the " + std::string(kStageNames[completed - 1]) +
                        " stage, which used other settings than the ones given; change only settings of the later "
                        "stages, or start from an earlier checkpoint:" + conflicts);
}

namespace {

std::vector<TeamUse> ThreadUseOf(const std::optional<Simulation>& sim) {
  return sim ? sim->ThreadUse() : std::vector<TeamUse>{};
}

// The steps a stage ran on each team size: the simulation's counts after it less those before. The
// bonded stage makes a new simulation, whose counts start at zero: a count that falls says so, and
// then the counts after it are the stage's (the die stages before it always run more steps).
std::map<int, std::int64_t> StepsOnThreads(const std::vector<TeamUse>& before, const std::vector<TeamUse>& after) {
  std::map<int, std::int64_t> steps;
  for (const TeamUse& u : after) steps[u.team] += u.steps;
  for (const TeamUse& u : before) steps[u.team] -= u.steps;
  if (std::any_of(steps.begin(), steps.end(), [](const auto& s) { return s.second < 0; })) {
    steps.clear();
    for (const TeamUse& u : after) steps[u.team] += u.steps;
  }
  std::erase_if(steps, [](const auto& s) { return s.second == 0; });
  return steps;
}

}  // namespace

ProtocolResult RunProtocol(const Scenario& scenario, const ProtocolOptions& options, std::optional<ProtocolCheckpoint> from) {
  detail::StageContext c(scenario, options);
  c.seated = from && from->seated ? from->seated : NewSeatedStates();
  if (from) {
    CheckResumable(from->scenario, from->record.completed, scenario.resolved);
    c.record = std::move(from->record);
    detail::NamingTimeStep(detail::kTimeStepSetting, [&] { c.sim.emplace(scenario.engine.model, std::move(from->state)); });
  }
  if (!options.checkpoint_dir.empty()) {
    std::filesystem::create_directories(options.checkpoint_dir);
    // Checkpoints of the stages still to run are from an older run: they must not be taken for this one's.
    for (int k = c.record.completed; k < kStageCount; ++k)
      std::filesystem::remove(CheckpointPath(options.checkpoint_dir, static_cast<Stage>(k)));
  }
  const auto stages = Stages();
  for (int k = c.record.completed; k <= static_cast<int>(options.last_stage); ++k) {
    detail::StageRunner& stage = *stages[k];
    c.BeginStage();
    const std::vector<TeamUse> use_before = ThreadUseOf(c.sim);
    const std::string stop = stage.Run(c);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - c.stage_start).count();
    c.record.stages.push_back({StageName(stage.id()), c.stage_steps, secs, stop, StepsOnThreads(use_before, ThreadUseOf(c.sim))});
    c.record.completed = k + 1;
    if (!options.checkpoint_dir.empty()) {
      const nlohmann::json meta = {{"format", kFormat}, {"stage", StageName(stage.id())},
                                   {"scenario", scenario.resolved}, {"record", c.record.ToJson()}};
      SaveCheckpoint(CheckpointPath(options.checkpoint_dir, stage.id()), c.sim->state(), meta.dump());
    }
    if (options.on_stage_end) options.on_stage_end(stage.id(), *c.sim, c.record);
  }
  return {std::move(c.record), std::move(c.diametral), scenario.resolved};
}

namespace detail {

void StageContext::BeginStage() {
  stage_steps = 0;
  stage_start = last_report = std::chrono::steady_clock::now();
}

void StageContext::Step(const char* stage) {
  if ((stage_steps & 31) == 0 && options.stop && options.stop())
    throw Interrupted(std::string(stage) + ": interrupted at step " + std::to_string(stage_steps) + " of the stage");
  const StepStatus st = sim->Step();
  ++stage_steps;
  if (!st.ok()) throw ProtocolError(std::string(stage) + ": " + st.message);
}

}  // namespace detail

}  // namespace agglofit::protocol
