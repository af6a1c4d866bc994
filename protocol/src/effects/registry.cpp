// The registry of effects (effects/effect.h): one row per effect, in a fixed order.
#include <algorithm>
#include <stdexcept>

#include "agglofit/protocol/effects/effect.h"

namespace agglofit::protocol {

namespace effects {
EffectSpec BondStrengthSpread();
EffectSpec BondSizeSpread();
EffectSpec BondSoftening();
EffectSpec ViscousBonds();
EffectSpec PressureDependentStrength();
EffectSpec CompactionDependentStrength();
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
      effects::CompactionDependentStrength(),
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

EffectValues ProbeValues(const EffectSpec& spec, const ProbeContext& context) {
  EffectValues v;
  if (spec.probe) v = spec.probe(context);
  for (const EffectParameter& p : spec.parameters) {
    auto it = std::find_if(v.values.begin(), v.values.end(), [&](const auto& kv) { return kv.first == p.key; });
    if (it == v.values.end()) v.values.emplace_back(p.key, p.default_value);
    else it->second = std::clamp(it->second, p.lo, p.hi);
  }
  return v;
}

double EffectValues::at(const std::string& key) const {
  for (const auto& [k, v] : values)
    if (k == key) return v;
  throw std::logic_error("effect parameter '" + key + "' was not parsed");
}

}  // namespace agglofit::protocol
