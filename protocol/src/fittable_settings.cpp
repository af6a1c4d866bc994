#include "agglofit/protocol/fittable_settings.h"

#include "agglofit/protocol/effects/effect.h"

namespace agglofit::protocol {

std::vector<FittableSetting> FittableSettings() {
  // The bond model (model_config.h); tau_c = sigma_c as the paper fits them (Sec. 4.1.3).
  std::vector<FittableSetting> s = {
      {"E_b", "engine.bond.E_b_Pa", "MPa", 1e6, 10.0, 3000.0, true, {}, ""},
      {"sigma_c", "engine.bond.sigma_c_Pa", "MPa", 1e6, 1.0, 100.0, true, {}, ""},
      {"tau_c", "engine.bond.tau_c_Pa", "MPa", 1e6, 1.0, 100.0, true, {}, "sigma_c"},
      {"bond_radius", "engine.bond.radius_m", "um", 1e-6, 1.0, 12.0, false, {"engine.bond.radius_rule=\"fixed\""}, ""},
  };
  for (const EffectSpec& e : EffectRegistry())
    for (const EffectParameter& p : e.parameters)
      s.push_back({e.name + "." + p.key, "effects." + e.name + "." + p.key, p.unit, 1.0, p.lo, p.hi, p.log, {}, ""});
  return s;
}

}  // namespace agglofit::protocol
