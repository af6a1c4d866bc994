#pragma once
// The scenario settings a fit may vary by a short name, with their reporting unit and default bounds:
// the bond parameters of the paper (Sec. 4.1.3) and every parameter an effect declares (the
// registry, effects/effect.h), so a new effect's parameters can be fitted without code. Any other
// setting can be fitted by its dotted key with explicit bounds (calibration/parameter_space.h).
#include <string>
#include <vector>

namespace agglofit::protocol {

struct FittableSetting {
  std::string name;            // short name, e.g. "E_b", "bond_strength_spread.weibull_modulus"
  std::string key;             // its dotted scenario key, e.g. "engine.bond.E_b_Pa"
  std::string unit;            // unit of the bounds and reported values, e.g. "MPa"
  double to_si = 1.0;          // value [unit] x to_si = value of the key
  double lo = 0.0, hi = 0.0;   // default bounds [unit]
  bool log = true;             // fitted on a log scale
  std::vector<std::string> fixes;  // assignments the value needs, e.g. engine.bond.radius_rule="fixed"
  std::string follows;         // set to this other setting's value when not fitted itself (tau_c = sigma_c)
};

// Every setting known by a short name, in a fixed order.
std::vector<FittableSetting> FittableSettings();

}  // namespace agglofit::protocol
