#pragma once
// The paper's five-stage protocol (Sec. 3, Fig. 3) as a list of stages over one Simulation:
//   filling -> compaction -> unloading -> relaxation -> diametral compression.
// Each stage is a small object with its own stop condition (stages.h). The runner times the stages,
// writes a checkpoint after each one (its metadata holds the resolved scenario and everything measured
// so far), and can resume from any of them, e.g. to rerun the diametral stage with other bond
// parameters on the same compacted tablet. Failures (a pressure the piston cannot reach, a relaxation
// that never settles, platens that never touch) end the run with a ProtocolError; the checkpoints
// written before stay.
#include <nlohmann/json.hpp>

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "agglofit/protocol/scenario.h"
#include "agglofit/protocol/tablet_measures.h"
#include "agglofit/protocol/stage.h"
#include "agglofit/engine/simulation.h"
#include "agglofit/protocol/engine_names.h"

namespace agglofit::protocol {

class ProtocolError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A run stopped from outside (ProtocolOptions::stop), not a failure of the run or of its settings.
class Interrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One row of compaction.csv (compaction and unloading).
struct CompactionRow {
  Stage stage;
  std::int64_t step;
  double time;               // [s]
  double piston_z;           // [m], the floor is at z = 0
  double sigma_z;            // F_piston / (pi R^2) [Pa]
  double porosity;           // 1 - solid volume / (pi R^2 piston_z)
  double coordination;       // contacts per particle
};

// One row of curve.csv: the diametral stage, per output interval (forces are interval means).
struct CurveRow {
  std::int64_t step;
  double time;                 // [s], since the loading began (after the seating)
  double dLD;                  // diametral deformation dL/D [-]
  double sigma1;               // P / (pi R t), Eq. 1 [Pa]
  double force_top, force_bottom;  // platen forces [N]
  std::size_t bonds_intact, bonds_broken;
  std::size_t tension_breaks, shear_breaks;  // cumulative
  double break_rate;           // (dN / d(dL/D)) / N0, Fig. 11c
  double kinetic_energy;       // [J]
  double kinetic_energy_ratio; // E_k / E_k at the start of the stage, Fig. 11d
  double mean_abs_fn;          // [N], Fig. 11a
  double coordination;         // CN
  double bond_coordination;    // BCN = 2 intact bonds / particles
};

struct StageRecord {
  std::string name;
  std::int64_t steps = 0;
  double wall_seconds = 0.0;
  std::string stop;  // why the stage ended
  // Steps on each number of threads: the engine chooses it step by step (thread_governor.h).
  std::map<int, std::int64_t> steps_on_threads;
};

// Everything the stages have measured; it travels in each checkpoint, so a resumed run reports it all.
struct ProtocolRecord {
  int completed = 0;  // number of stages done
  std::vector<StageRecord> stages;
  // filling
  double die_radius = 0.0, fill_height = 0.0, solid_volume = 0.0, mean_radius = 0.0;
  std::size_t die_wall = 0, floor_wall = 0, piston_wall = 0;
  // compaction and unloading
  std::vector<CompactionRow> compaction;
  double sigma_z_reached = 0.0, porosity_in_die = 0.0, coordination_in_die = 0.0, porosity_unloaded = 0.0;
  // At the end of compaction: porosity from the occupied volume (overlaps counted once, on a lattice),
  // beside porosity_in_die from the sum of the sphere volumes; contacts deeper than the smaller radius.
  double porosity_in_die_occupied = 0.0;
  std::size_t contacts_in_die = 0, deep_contacts_in_die = 0;
  double max_overlap_over_radius_in_die = 0.0;
  // relaxation
  double tablet_radius = 0.0, tablet_thickness = 0.0, tablet_y_min = 0.0, tablet_y_max = 0.0;
  Vec3 tablet_centre = Vec3::Zero();
  double coordination_relaxed = 0.0, relaxation_ke_peak = 0.0, relaxation_ke_end = 0.0;
  double relaxation_drift_speed = 0.0;  // mean velocity removed at the end [m/s]
  double relaxation_spin = 0.0;         // rigid rotation removed at the end [rad/s]
  std::size_t removed_particles = 0;    // off the tablet after relaxation: escaped, or dangling ...
  std::size_t dangling_removed = 0;     // ... of them: hanging from the tablet by a single contact

  nlohmann::json ToJson() const;
  static ProtocolRecord FromJson(const nlohmann::json& j);
};

struct ProfilePoint {
  double y_over_D;       // RVE centre relative to the tablet centre, over D
  double sigma_x;        // Eq. 12 sigma_xx, tension positive as in Fig. 11b [Pa]
  double normalised;     // sigma_x / max sigma_x of the profile
};

// Is the tablet seated between the platens while it loads? Over the rows before the peak with
// sigma_1 >= 10 % of the peak: the largest |F_top - F_bottom| / mean force (a sliding or rolling
// tablet is accelerated by the difference), and the largest fall of sigma_1 below its running
// maximum over the peak (dead travel: the curve rising, falling back and only then loading).
// A slide can start early, when the load is a few per cent of the peak and its fall is small against
// the peak: the curve of a 5,000-particle tablet rose to 0.04 MPa, fell to zero, and loaded only
// from dL/D 0.019 to a peak of 0.83 MPa at 0.049 (against 0.027 for its neighbours), a fall of 5 % of
// the peak. So `load_lost` is the largest fall of sigma_1 below its running maximum over that
// maximum, once the maximum has reached 2 % of the peak and twice the seating preload
// `preload_sigma1` [Pa] (below that a weak ductile tablet still settles under the preload: one of
// 0.29 MPa rose to 6.6 kPa and fell back to 2 kPa): a tablet that gives up more than half of the
// load it had taken has lost its seat. Passed: force_imbalance and pre_peak_drop within
// `tolerance` (10 %, the check the fidelity tests and the README use) and load_lost at most 0.5.
struct SeatingCheck {
  double force_imbalance = 0.0;
  double pre_peak_drop = 0.0;
  double load_lost = 0.0;
  bool Passed(double tolerance = 0.1) const {
    return force_imbalance <= tolerance && pre_peak_drop <= tolerance && load_lost <= 0.5;
  }
};
SeatingCheck CheckSeating(const std::vector<CurveRow>& curve, std::size_t peak_row, double preload_sigma1 = 0.0);

struct DiametralResult {
  std::vector<CurveRow> curve;
  std::size_t peak_row = 0;
  std::vector<ProfilePoint> profile;  // at the peak
  BondFormation formation;
  double bond_coordination_initial = 0.0;
  // BCN of the particles more than two mean diameters inside the tablet (the surface left out).
  double bond_coordination_interior = 0.0;
  std::size_t interior_particles = 0;
  double mean_overlap_over_r = 0.0;   // mean delta_n of the bonded pairs / mean radius
  BondForceStatistics bond_forces_at_peak;  // the intact bonds' forces at the peak (Sec. 4.1.2)
  std::size_t bonds_broken = 0, tension_breaks = 0, shear_breaks = 0;
  double loading_step_factor = 1.0;  // the loading's step over engine.time_step_s (LoadingStepFactor)
  // Seating (scenario.h): its steps, the platen travel it took over D, the bonds it broke.
  std::int64_t seating_steps = 0;
  double seating_travel_over_D = 0.0;
  std::size_t seating_bonds_broken = 0;
  // The most spheres each platen touched at once while seating (counted only when
  // diametral.seating_min_contacts > 1; 0 otherwise).
  std::int64_t seating_spheres_top = 0, seating_spheres_bottom = 0;
  // Times the tablet was stopped while seated but still moving (diametral.rigid_motion "seating").
  std::int64_t seating_stops = 0;
  // diametral.seating_bonds "reference": the seating on the reference bonds, its steps (counted in
  // seating_steps only by the run that made it) and the reference bonds it broke; whether this run
  // started from a seated state an earlier run made.
  std::int64_t seating_reference_steps = 0;
  std::size_t seating_reference_bonds_broken = 0;
  bool seating_reused = false;
  // The platen forces when the seating was confirmed, and the preload they were held to [N].
  double seated_force_top = 0.0, seated_force_bottom = 0.0, seating_preload = 0.0;
  SeatingCheck seating_check;  // of the recorded curve
  std::string stop;
  // The tablet at the peak row (the crack-pattern VTK), taken when ProtocolOptions::peak_snapshot.
  Snapshot peak;
};

struct ProtocolResult {
  ProtocolRecord record;
  DiametralResult diametral;
  nlohmann::json scenario;  // resolved
};

struct ProgressInfo {
  const char* stage;
  std::int64_t stage_steps;
  std::string quantity;      // e.g. "sigma_z 12.3 MPa" or "dL/D 0.0123"
  double fraction;           // estimated progress of the stage in [0, 1], < 0 when unknown
  double steps_per_second;
  std::int64_t fraction_from_step = 0;  // the stage step from which `fraction` counts the progress
  double eta_seconds = -1.0;            // the time left by `fraction` and the rate since then, < 0 unknown
};

struct ProtocolOptions {
  using Progress = std::function<void(const ProgressInfo&)>;
  std::string checkpoint_dir;  // empty: no checkpoints
  bool peak_snapshot = false;  // keep DiametralResult::peak (a Snapshot taken at every new peak row)
  Stage last_stage = Stage::kDiametral;  // stop after this stage (e.g. prepare a relaxed tablet)
  double progress_seconds = 1.0;
  Progress progress;
  // After each stage (after its checkpoint): snapshots, tests of the stop conditions.
  std::function<void(Stage, const Simulation&, const ProtocolRecord&)> on_stage_end;
  // Asked every 32 steps on the thread that runs the stages (so it may read a flag another thread
  // sets); true ends the run with Interrupted. The checkpoints of the stages done before stay.
  std::function<bool()> stop;
};

// The checkpoint a stage leaves: <dir>/<k>_<stage>.ckpt, k = 1..5.
std::string CheckpointPath(const std::string& dir, Stage s);

// The tablet seated on the reference bonds (diametral.seating_bonds "reference", scenario.h), by
// the settings that shape it. Copies of a checkpoint share it, so the runs of a fit that all start
// from one relaxed tablet seat it once. Safe to share between threads.
class SeatedStates;
std::shared_ptr<SeatedStates> NewSeatedStates();

struct ProtocolCheckpoint {
  nlohmann::json scenario;  // the resolved scenario of the run that wrote it
  ProtocolRecord record;
  State state;
  std::shared_ptr<SeatedStates> seated = NewSeatedStates();
};
// Throws CheckpointError (damaged file) or ProtocolError (not a protocol checkpoint).
ProtocolCheckpoint ReadProtocolCheckpoint(const std::string& path);

// Throws ProtocolError when `scenario` changes a setting that a stage completed in `from` used.
void CheckResumable(const nlohmann::json& from_scenario, int completed, const nlohmann::json& scenario);

// Runs every stage, or (with `from`) the stages after the checkpoint's.
ProtocolResult RunProtocol(const Scenario& scenario, const ProtocolOptions& options,
                           std::optional<ProtocolCheckpoint> from = std::nullopt);

}  // namespace agglofit::protocol
