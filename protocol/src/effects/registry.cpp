// The registry of effects (effects/effect.h): one row per effect, in a fixed order.
#include <stdexcept>

#include "agglofit/protocol/effects/effect.h"

namespace agglofit::protocol {

namespace effects {
EffectSpec BondStrengthSpread();
EffectSpec BondSizeSpread();
EffectSpec BondSoftening();
EffectSpec ViscousBonds();
EffectSpec PressureDependentStrength();
EffectSpec MachineCompliance();
EffectSpec Seating();
EffectSpec ContactAdhesion();
EffectSpec PlatenFriction();
}  // namespace effects

const std::vector<EffectSpec>& EffectRegistry() {
  static const std::vector<EffectSpec> registry = {
      effects::BondStrengthSpread(),
      effects::BondSizeSpread(),
      effects::BondSoftening(),
      effects::ViscousBonds(),
      effects::PressureDependentStrength(),
      effects::MachineCompliance(),
      effects::Seating(),
      effects::ContactAdhesion(),
      effects::PlatenFriction(),
  };
  return registry;
}

const EffectSpec* FindEffect(const std::string& name) {
  for (const EffectSpec& e : EffectRegistry())
    if (e.name == name) return &e;
  return nullptr;
}

double EffectValues::at(const std::string& key) const {
  for (const auto& [k, v] : values)
    if (k == key) return v;
  throw std::logic_error("effect parameter '" + key + "' was not parsed");
}

}  // namespace agglofit::protocol
