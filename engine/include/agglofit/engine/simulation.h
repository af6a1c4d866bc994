#pragma once
// One time step reads like a table of contents:
//   half kick + drift; move walls; rebuild the neighbour list if needed; contact forces; bond forces;
//   per-particle forces (bonds' other side, walls, gravity) with the closing half kick; check the state.
// Velocity Verlet (kick-drift-kick) for translation and rotation of spheres: second order and
// symplectic for conservative forces; velocity-dependent forces see the half-step velocity.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "agglofit/engine/model.h"
#include "agglofit/engine/memory_use.h"
#include "agglofit/engine/state.h"
#include "agglofit/engine/thread_governor.h"

namespace agglofit::engine {

struct StepStatus {
  enum class Code { kOk, kNotFinite, kRunawayOverlap };
  Code code = Code::kOk;
  std::int64_t particle_id = -1;  // the offending particle (stable id)
  std::int64_t step = 0;
  std::string message;
  bool ok() const { return code == Code::kOk; }
};

struct BondFormation {
  std::size_t bonds = 0;
  double mean_overlap = 0.0;  // mean delta_n of the bonded pairs at creation [m]
  double radius = 0.0;        // bond radius for the mean-overlap and fixed rules [m]
};

// One particle's contact with a wall: what a wall's force is summed from (Simulation::wall_touches_).
struct WallTouch {
  std::uint32_t particle;
  Vec3 force;  // on the wall [N]
};

class Simulation {
 public:
  // Validates the time step against the stability bound (throws TimeStepError above it).
  Simulation(Model model, State state);

  StepStatus Step();
  // Runs up to n steps; stops early at a failed status.
  StepStatus Run(std::int64_t n);

  // Replaces the model (e.g. a new stage's laws); rechecks the time step.
  void SetModel(Model model);
  // Creates bonds between every overlapping pair with the model's bond parameters (and its bond
  // hooks' per-bond properties). The model is not changed: the bonded stage's contact law (the
  // paper's: without adhesion) is the caller's to set. Throws if bonds exist already (bonds form once).
  BondFormation FormBonds();
  // Discards contact histories of a wall and deactivates it.
  void RemoveWall(std::size_t wall);
  // Removes the marked particles (remove[i] != 0) before bonds exist; keeps the contact histories
  // of the others; returns how many went. For particles that have left a tablet, or hang from it by
  // one contact. When a removed particle touched another, the next step re-evaluates the forces
  // (one extra tangential increment for the remaining pairs: meant for a tablet at rest).
  std::size_t RemoveParticles(const std::vector<std::uint8_t>& remove);
  // Adds a wall (its history is sized to the particles).
  std::size_t AddWall(Wall w);

  const Model& model() const { return model_; }
  const State& state() const { return state_; }
  State& mutable_state() { return state_; }
  // Moves the state out (the simulation is left empty), e.g. to hand a prepared sample on.
  State ReleaseState() && { return std::move(state_); }

  // Makes f and t hold the forces of the current positions (done lazily by Step as well).
  StepStatus EvaluateForces();

  // The team of the last step's parallel loops (thread_governor.h), for measures between steps.
  int team() const { return team_; }
  // Steps and their wall time at each team size so far (thread_governor.h), largest team first.
  std::vector<TeamUse> ThreadUse() const;

  // The state's arrays and the scratch this simulation keeps between steps (memory_use.h).
  std::vector<MemoryItem> MemoryUse() const;

 private:
  bool NeedsRebuild(double max_displacement2) const;
  void RebuildNeighbours();
  void ReorderParticles();  // also renames the live contacts the pair list holds
  void PermuteWallHistories(const std::vector<std::uint32_t>& order);
  void KeepBuildPositions();  // x_at_build = the positions now
  // Forces of the current positions, then the closing half kick `kick` [s] (0: none).
  StepStatus ComputeForces(double kick);
  void CheckModel() const;
  void ChooseTeam();
  StepStatus Advance();  // one step with the team chosen

  Model model_;
  State state_;
  // The walls' contacts of the last force evaluation, per thread and per active wall.
  std::vector<std::vector<std::vector<WallTouch>>> wall_touches_;
  // The team of the parallel loops, chosen per step from measured step times.
  std::optional<ThreadGovernor> governor_;
  int team_ = 1;
  bool nested_ = false;
};

// Deterministic sums over long arrays: fixed chunks summed in order, whatever the thread count.
// team: the threads to sum with (0: the OpenMP limit).
Vec3 OrderedSum(const std::vector<Vec3>& a, int team = 0);
double OrderedSum(const std::vector<double>& a, int team = 0);

}  // namespace agglofit::engine
