#pragma once
// Effects: opt-in physics beyond the paper's model (SPEC.md), each a named extension with its own
// parameters, switched on under `effects.<name>` in the scenario:
//
//   "effects": {"bond_strength_spread": {"weibull_modulus": 5}}          (on)
//   "effects": {"bond_strength_spread": {"enabled": false}}              (registered, off)
//
// An effect changes the physics only through these hook points, so the core stays the paper's:
//   engine (effects/bond_hooks.h)  bond creation (per-bond radius, stiffness, strength), the bond
//                                  law once its strength is reached (with the bond's damage), and
//                                  loads added to every intact bond in each step (AddLoads, with the
//                                  bond's kinematics, e.g. a dashpot; DashpotTime tells the time-step
//                                  guard about it);
//   BondedContactLaw               the particle contact law of the bonded (diametral) stage;
//   BondedWallLaw                  the particle-wall law of the bonded stage (the platens);
//   PlatenMotion                   the platen velocities in the diametral stage;
//   Measure                        the displacement and force the machine records (a curve row).
// Each effect declares the stages it acts in: the stage table (stage_settings.h) derives from it
// which cached tablets it invalidates and what a resumed run may change. With every effect off, a run
// is the baseline bit for bit (tests/protocol/effects_test.cpp).
//
// Adding an effect that uses these hooks: one source file in protocol/src/effects/ (its class, its
// essay, its Spec()), one row in protocol/src/effects/registry.cpp, its tests in
// tests/protocol/effects/<name>_test.cpp (the build picks up both files by themselves), one README row.
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "agglofit/engine/effects/bond_hooks.h"
#include "agglofit/engine/model.h"
#include "agglofit/protocol/stage.h"

namespace agglofit::protocol {

struct CurveRow;

// What the platens see in one step of the diametral stage.
struct PlatenState {
  double gap = 0.0;               // current distance between the platens [m]
  double seated_gap = 0.0;        // the gap dL/D counts from [m]
  double force_top = 0.0, force_bottom = 0.0;  // compressive platen forces [N]
  double platen_speed = 0.0;      // the nominal closing speed [m/s]
  double diameter = 0.0;          // tablet diameter D [m]
};

// The tablet a measured row belongs to.
struct MeasureContext {
  double diameter = 0.0;   // D [m]
  double area = 0.0;       // pi R t [m^2], sigma_1 = P / area
};

class Effect {
 public:
  virtual ~Effect() = default;
  // Engine hooks on the bonds (none: the paper's bonds).
  virtual std::shared_ptr<const engine::BondHooks> BondHooks() const { return nullptr; }
  // The contact law between particles in the bonded stage. `bonded` holds the paper's (the
  // compaction law without adhesion); `compaction` is the law of stages 1-4.
  virtual void BondedContactLaw(const engine::ContactLaw& /*compaction*/, engine::ContactLaw& /*bonded*/) const {}
  // The particle-wall law of the bonded stage, whose only walls are the platens. `bonded_walls` holds
  // the paper's (the law of stages 1-4 at the walls: the particle law with the wall friction, no
  // adhesion); `compaction_walls` is that law as stages 1-4 used it.
  virtual void BondedWallLaw(const engine::ContactLaw& /*compaction_walls*/, engine::ContactLaw& /*bonded_walls*/) const {}
  // The platens' velocities along +y (bottom) and -y (top) for the next step, after the protocol's
  // own closing and balance [m/s].
  virtual void PlatenMotion(const PlatenState& /*s*/, double& /*v_bottom*/, double& /*v_top*/) const {}
  // What the machine records of a curve row: its displacement (dLD) and forces.
  virtual void Measure(const MeasureContext& /*c*/, CurveRow& /*row*/) const {}
};

// An effect that acts through the engine's bond hooks alone (most bond effects).
class BondHooksEffect final : public Effect {
 public:
  explicit BondHooksEffect(std::shared_ptr<const engine::BondHooks> hooks) : hooks_(std::move(hooks)) {}
  std::shared_ptr<const engine::BondHooks> BondHooks() const override { return hooks_; }

 private:
  std::shared_ptr<const engine::BondHooks> hooks_;
};

// A parameter of an effect: its key under effects.<name> (unit in the name where it has one), its
// default, its admissible range, and how a fit should vary it (the range is the default bounds).
struct EffectParameter {
  std::string key;
  std::string unit;  // "-" for a pure number
  double default_value = 0.0;
  double lo = 0.0, hi = 0.0;
  bool log = true;   // fitted on a log scale
  // Varied by the gap diagnosis (calibration/gap/diagnosis.h); false for a scale that the base
  // parameters already set (it would make the refit degenerate).
  bool diagnosed = true;
  // The value at which the effect leaves the curve as the baseline, where one exists in the range
  // (NaN: none); the gap diagnosis weakens an infeasible probe towards it.
  double off_value = std::numeric_limits<double>::quiet_NaN();
};

// What the gap diagnosis knows of the data and the tablet when it switches an effect on to see how
// the curve moves (its probe).
struct ProbeContext {
  double peak_sigma1_Pa = 0.0;   // the data's peak
  double peak_dLD = 0.0;         // where it lies
  double diameter_m = 0.0, thickness_m = 0.0;  // the simulated tablet
};

// The parameter values of one use of an effect, by key.
struct EffectValues {
  std::vector<std::pair<std::string, double>> values;
  double at(const std::string& key) const;
};

// One row of the registry.
struct EffectSpec {
  std::string name;     // its key under effects
  std::string summary;  // one line: what it models
  StageMask stages;     // the stages it acts in
  std::vector<EffectParameter> parameters;
  std::function<std::shared_ptr<const Effect>(const EffectValues&)> make;
  // A strength at which the effect shows clearly on a curve like the data (the gap diagnosis's probe);
  // empty: the parameters' defaults. Needed where the visible strength depends on the tablet's size.
  std::function<EffectValues(const ProbeContext&)> probe = {};
};

// The probe values of an effect (EffectSpec::probe, or the defaults), clamped to the bounds.
EffectValues ProbeValues(const EffectSpec& spec, const ProbeContext& context);

// Every effect the protocol knows, in a fixed order.
const std::vector<EffectSpec>& EffectRegistry();
// nullptr when `name` is not registered.
const EffectSpec* FindEffect(const std::string& name);

// An effect switched on in a scenario.
struct ActiveEffect {
  const EffectSpec* spec = nullptr;
  EffectValues values;
  std::shared_ptr<const Effect> effect;
};

}  // namespace agglofit::protocol
