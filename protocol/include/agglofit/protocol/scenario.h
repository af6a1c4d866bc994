#pragma once
// A tablet scenario: the engine configuration plus the five stages of the paper's protocol
// (Sec. 3, Fig. 3; SPEC "Walls and stages"). JSON, every key optional, defaults Table 1 and SPEC.md:
//
// {
//   "engine": { ... model_config.h ... },
//   "sample": {"particles": 5000, "seed": 1,
//              "die_diameter_m": 2.5e-3 (N/120000)^(1/3)   (SPEC "Particles": the die scales with N),
//              "fill_solid_fraction": 0.30,                  random insertion at this solid fraction
//              "settle": {"gravity_m_s2": 9.81e-3, "kinetic_energy_ratio": 0.01, "max_steps": 2000000}},
//                                                            absent: no settling (the piston approach below)
//   "compaction": {"sigma_z_Pa": 153e6, "piston_speed_m_s": 1e-3,
//                  "approach_speed_m_s": 1e-2, "approach_until_sigma_z_Pa": 0.2e6,
//                  "approach_confirm_steps": 100,
//                  "record_every_steps": 500, "max_steps": 20000000},
//   "unloading": {"piston_speed_m_s": <compaction piston speed>, "max_steps": 5000000},
//   "relaxation": {"die_release_speed_m_s": <unloading piston speed>, "kinetic_energy_ratio": 0.01,
//                  "rms_speed_fraction": 0.01,
//                  "min_steps": 2000, "max_steps": 1000000, "check_every_steps": 50,
//                  "ringing_after_steps": 200000, "ringing_amplitude_fraction": 1e-3},
//   "diametral": {"platen_speed_m_s": 1e-3, "stop_fraction_of_peak": 0.3, "min_dLD_for_stop": 0.005,
//                 "min_broken_fraction": 0.01,
//                 "max_dLD": 0.1, "output_every_dLD": 3.92e-5, "initial_gap_m": 0,
//                 "rve_fraction_of_D": 0.1, "profile_points": 19,
//                 "seating_sigma1_Pa": 5e3, "seating_tolerance": 0.1, "seating_confirm_steps": 300,
//                 "seating_max_steps": 300000, "seating_max_travel_over_D": 0.1, "platen_balance_gain": 10,
//                 "seating_min_contacts": 1, "time_step_factor": "auto", "rigid_motion": "free",
//                 "seating_bonds": "test", "seating_reference_E_b_Pa": 220e6,
//                 "seating_reference_sigma_c_Pa": 12e6},
//   "effects": {"<name>": {"enabled": true, <its parameters>}, ...}   (effects/effect.h; none by default)
// }
//
// Filling: the paper lets the inserted particles settle under gravity. With the density scaled by
// 1e6 and gravity divided by it, settling would take ~1e7 steps, so the piston instead approaches
// at approach_speed until sigma_z has stayed above approach_until_sigma_z for approach_confirm_steps
// (SPEC.md allows this); from there it moves at piston_speed.
// sample.settle lets the powder settle instead, as the paper does, under gravity_m_s2 along -z (the
// paper's scaled 9.81e-6 m/s^2 would take ~1e7 steps; 9.81e-3 lands the particles at a few mm/s in
// ~1e5 steps), until the kinetic energy has fallen to kinetic_energy_ratio of its peak; then gravity
// is the engine's again, the piston is placed on the top of the bed and compacts at piston_speed from
// there, without the fast approach. Only a scenario that gives "settle" has it in its resolved form,
// so tablets prepared without it stay resumable. The paper does not say how the die is
// removed; here it widens at the unloading speed until the tablet is free (relaxation stage).
// platen_speed is the closing speed of the gap between the two platens (each moves at half of it),
// so dL/D grows at platen_speed / D.
// Seating (SPEC "Walls and stages"; the paper is silent): a lab tablet sits on its platen before the
// test and the machine starts the displacement at a small contact load. Here the tablet floats (its
// scaled weight is nothing against the contact forces) and weighs 1e6 times its real mass, so a
// platen meeting its first protruding sphere throws it at the other platen: on a 2,000-particle
// tablet the curve rose to 0.06 MPa, fell to zero and only then began, with the two platen forces
// 2.5x apart. So each platen first closes at half the platen speed until its own force reaches the
// preload seating_sigma1 (as sigma_1 = F / (pi R t)), then stands still, and closes again whenever
// its force falls below it, until both forces are at least (1 - seating_tolerance) of the preload
// and the tablet's centre of mass is at rest (below 1 % of the platen speed) for
// seating_confirm_steps. The test then runs at the platen speed, and dL/D counts from that seated
// gap. seating_sigma1_Pa = 0 skips seating (dL/D then counts from the tablet's extent).
// seating_min_contacts k (default 1: the platen stops on the first sphere that carries the
// preload): with k > 1 a platen also keeps closing, whatever its force, until it has touched k
// spheres at once, so that a protruding sphere or cluster gives way during the seating, not in the
// test (seated on its first sphere, a 5,000-particle tablet lost all its load when that sphere's
// bonds broke under one platen, and its peak moved from dL/D 0.027 to 0.049), and then backs off to
// at most twice the preload. Not the default: the seated state then depends on the bonds, and on
// the twin tablets a fit on the packing that made the data missed E_b by 18 % (README "Seating").
// seating_bonds "reference" takes that dependence away: the tablet is seated once on bonds of the
// reference modulus and strength (seating_reference_E_b_Pa, _sigma_c_Pa, tau_c = sigma_c, no
// effect's bond extensions), and each test then starts from that seated state with its own bonds on
// the same pairs (radii from the relaxed tablet, as always), each with the state of its reference
// bond there: its loads and whether the seating broke it (re-formed stress-free and all intact, the
// tablet lost 10-44 % of its load before the peak on 8 of 20 1,000-particle tablets), the platens seated
// again on their first spheres (k = 1). Copies of the relaxed checkpoint share the seated state
// (protocol.h), so a fit seats each tablet once. "test" (the default): seated on the test's bonds.
// Balance: for the same reason a tablet whose two sides yield differently would need a force to move
// its heavy centre of mass where the compliances put it, and the two platen forces would differ
// (by 24 % before the peak on one 2,000-particle tablet, in a rigid-body oscillation whose period
// is about the length of the test). A lab tablet is massless at this scale, and only the closing of
// the gap is prescribed. So the platens' common motion follows the tablet: it moves towards the
// platen that pushes harder, at platen_balance_gain x (v/2) x the relative force difference, at
// most v/2 (one platen at rest, the other at the full closing speed). The gap still closes at the
// platen speed. 0: both platens at +-v/2.
// rigid_motion: a lab tablet is massless at this scale and cannot roll or slide between the platens
// on its inertia; ours, 1e6 times heavier, can, and on platens of friction 0.1 a seated 1,000-particle
// tablet slid at 10 % of the platen speed for 10,000 steps and more. "seating": when the
// forces are right but the centre of mass is not at rest, the tablet's rigid-body motion (its
// centre-of-mass velocity and rigid rotation) is removed there, as a hand sets the tablet down, and
// the confirmation starts again; the test itself runs free. "held": after each step of the seating
// and the loading, the centre-of-mass velocity across the loading axis (x and z) and the rigid
// rotation are removed (as LAMMPS's fix momentum does). "free" (the default): neither. Relative
// velocities, and so the bond and contact forces, do not change.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>

#include "agglofit/engine/model_config.h"
#include "agglofit/protocol/effects/effect.h"
#include "agglofit/protocol/engine_names.h"

namespace agglofit::protocol {

struct SampleSpec {
  std::size_t particles = 5000;
  std::uint64_t seed = 1;
  double die_diameter = 0.0;         // [m]
  double fill_solid_fraction = 0.30;  // [-]
  double settle_gravity = 0.0;               // [m/s^2] acceleration of the settling; 0: no settling (absent)
  double settle_kinetic_energy_ratio = 0.01;  // the bed has settled when E_k <= this x its peak
  std::int64_t settle_max_steps = 2000000;
};

struct CompactionSpec {
  double sigma_z = 153e6;              // target axial stress F/(pi R^2) [Pa]
  double piston_speed = 1e-3;          // [m/s], Sec. 3
  double approach_speed = 1e-2;        // [m/s], before sigma_z first reaches approach_until
  double approach_until = 0.2e6;       // [Pa]
  std::int64_t approach_confirm = 100;  // sigma_z must stay above approach_until this many steps
                                        // (a jammed sample, not one particle's impact)
  std::int64_t record_every = 500;     // steps between rows of compaction.csv
  std::int64_t max_steps = 20000000;
};

struct UnloadingSpec {
  double piston_speed = 1e-3;  // [m/s]
  std::int64_t max_steps = 5000000;
};

struct RelaxationSpec {
  double die_release_speed = 1e-3;     // the die radius grows at this speed until it is free [m/s]
  double kinetic_energy_ratio = 0.01;  // stop when E_k <= ratio x the peak E_k of the stage,
  double rms_speed_fraction = 0.01;    // ... or the rms speed <= this x die_release_speed
  std::int64_t min_steps = 2000;
  std::int64_t max_steps = 1000000;
  std::int64_t check_every = 50;
  // The paper's normal contact dissipates nothing on its elastic branch, so a loose compact (1 or
  // 21 MPa) keeps ringing: its rms speed stays above the thresholds above while the particles move by
  // nanometres. After ringing_after steps the tablet also counts as settled once the amplitude of that
  // motion, rms speed / omega (omega of two mean spheres on the unloading spring k2), is below
  // ringing_amplitude_fraction x the mean radius.
  std::int64_t ringing_after = 200000;
  double ringing_amplitude_fraction = 1e-3;
};

struct DiametralSpec {
  double platen_speed = 1e-3;          // closing speed of the platen gap [m/s]
  double stop_fraction = 0.3;          // stop once sigma_1 < this x its peak, past the peak
  double min_dLD_for_stop = 0.005;     // ... and not before this dL/D (start-up noise)
  double min_broken_fraction = 0.01;   // ... and not before this fraction of the bonds has broken
  double max_dLD = 0.1;                // stop here in any case
  double output_every_dLD = 3.92e-5;   // one curve row per this increment (Fig. 11c's Delta L0 / D)
  double initial_gap = 0.0;            // gap between each platen and the tablet at the start [m]
  double rve_fraction = 0.1;           // RVE of Eq. 12: (this x D)^2 x t
  int profile_points = 19;             // RVE centres along y for the sigma_x profile
  double seating_sigma1 = 5e3;         // preload of the seating, as sigma_1 [Pa]; 0: no seating
  double seating_tolerance = 0.1;      // each platen force at least (1 - this) x the preload
  std::int64_t seating_confirm = 300;  // ... for this many consecutive steps, the tablet at rest
  std::int64_t seating_max_steps = 300000;
  double seating_max_travel = 0.1;     // the platens may close by this x D while seating [-]
  double platen_balance_gain = 10.0;   // common platen motion per relative force difference [-]
  // The loading step over engine.time_step_s (seating runs at 1) [-]; nullopt: "auto", for which
  // see LoadingStepFactor.
  std::optional<double> time_step_factor;
  std::int64_t seating_min_contacts = 1;  // spheres each platen must touch to count as seated
  // rigid_motion: when the tablet's sliding, rolling and spinning are removed (above).
  enum class RigidMotion { kFree, kStoppedWhenSeated, kHeld };
  RigidMotion rigid_motion = RigidMotion::kFree;
  // seating_bonds: which bonds the tablet is seated on (above).
  enum class SeatingBonds { kTest, kReference };
  SeatingBonds seating_bonds = SeatingBonds::kTest;
  double seating_reference_E_b = 220e6;     // [Pa]
  double seating_reference_sigma_c = 12e6;  // [Pa], also the reference tau_c
};

// "auto" takes 2 for tablets of at least this many particles and 1 below: at 2,000 and 5,000
// particles a factor of 2 moves sigma_f and the rising curve by less than 1 % and leaves the platens'
// balance as it is; on a 300-particle tablet it lets the platen forces drift apart (README
// "Protocol speed").
inline constexpr std::size_t kDoubleStepMinParticles = 2000;

// The loading's time-step factor for a tablet of `particles` spheres. "auto" keeps 1 where twice the
// step is above the bonded tablet's stability bound (`doubled_is_stable` false): stiff bonds lower the
// bound (E_b 2.5 GPa: 1.8x the default step), and a fit must not lose such a point to a step it did
// not choose. A number is taken as it is, and the guard refuses it where it is unstable.
inline double LoadingStepFactor(const DiametralSpec& spec, std::size_t particles, bool doubled_is_stable = true) {
  if (spec.time_step_factor) return *spec.time_step_factor;
  return particles >= kDoubleStepMinParticles && doubled_is_stable ? 2.0 : 1.0;
}

struct Scenario {
  EngineConfig engine;
  SampleSpec sample;
  CompactionSpec compaction;
  UnloadingSpec unloading;
  RelaxationSpec relaxation;
  DiametralSpec diametral;
  std::vector<ActiveEffect> effects;  // switched on, in the registry's order (effects/effect.h)
  nlohmann::json resolved;  // the whole configuration with every default filled in
};

// Parses and validates (ConfigError names the JSON path, value, unit and expectation).
Scenario ParseScenario(const nlohmann::json& j, const std::string& path = "$");

// Applies "a.b.c=value" to a JSON document; value is parsed as JSON, or taken as a string if it is
// not valid JSON. Throws ConfigError for a malformed assignment.
void ApplyOverride(nlohmann::json& j, const std::string& assignment);

}  // namespace agglofit::protocol
