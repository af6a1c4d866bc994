#include "agglofit/calibration/parameter_space.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "agglofit/protocol/scenario.h"

namespace agglofit::calibration {

double Parameter::FromUnit(double u) const {
  return log ? lo * std::pow(hi / lo, u) : lo + u * (hi - lo);
}

double Parameter::ToUnit(double value) const {
  return log ? std::log(value / lo) / std::log(hi / lo) : (value - lo) / (hi - lo);
}

double Parameter::DerivativeFromUnit(double u) const {
  return log ? FromUnit(u) * std::log(hi / lo) : hi - lo;
}

ParameterSpace ParameterSpace::Make(const std::vector<std::string>& names) {
  ParameterSpace s;
  const bool tau_fitted = std::find(names.begin(), names.end(), "tau_c") != names.end();
  for (const std::string& n : names) {
    if (n == "E_b") s.params_.push_back({"E_b", "MPa", 1e6, {"engine.bond.E_b_Pa"}, 10.0, 3000.0, true});
    else if (n == "sigma_c") {
      Parameter p{"sigma_c", "MPa", 1e6, {"engine.bond.sigma_c_Pa"}, 1.0, 100.0, true};
      if (!tau_fitted) p.paths.push_back("engine.bond.tau_c_Pa");  // Sec. 4.1.3: sigma_c = tau_c
      s.params_.push_back(p);
    } else if (n == "tau_c") s.params_.push_back({"tau_c", "MPa", 1e6, {"engine.bond.tau_c_Pa"}, 1.0, 100.0, true});
    else if (n == "bond_radius") s.params_.push_back({"bond_radius", "um", 1e-6, {"engine.bond.radius_m"}, 1.0, 12.0, false});
    else throw std::invalid_argument("unknown fit parameter '" + n + "'; known: E_b, sigma_c, tau_c, bond_radius");
  }
  return s;
}

std::vector<double> ParameterSpace::Values(const std::vector<double>& u) const {
  std::vector<double> v(u.size());
  for (std::size_t k = 0; k < u.size(); ++k) v[k] = params_[k].FromUnit(u[k]);
  return v;
}

std::vector<double> ParameterSpace::Normalised(const std::vector<double>& values) const {
  std::vector<double> u(values.size());
  for (std::size_t k = 0; k < values.size(); ++k) u[k] = params_[k].ToUnit(values[k]);
  return u;
}

void ParameterSpace::Apply(const std::vector<double>& values, nlohmann::json& scenario) const {
  for (std::size_t k = 0; k < params_.size(); ++k) {
    for (const std::string& path : params_[k].paths) {
      nlohmann::json v = values[k] * params_[k].to_si;
      protocol::ApplyOverride(scenario, path + "=" + v.dump());
    }
    if (params_[k].name == "bond_radius") protocol::ApplyOverride(scenario, "engine.bond.radius_rule=\"fixed\"");
  }
}

nlohmann::json ParameterSpace::Describe(const std::vector<double>& values) const {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t k = 0; k < params_.size(); ++k) j[params_[k].name + "_" + params_[k].unit] = values[k];
  return j;
}

}  // namespace agglofit::calibration
