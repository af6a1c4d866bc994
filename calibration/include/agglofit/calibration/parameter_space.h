#pragma once
// The parameters a fit varies: name, unit, bounds, log or linear transform, and where each goes in
// the scenario JSON. Optimisers see normalised coordinates u in [0, 1] per parameter.
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace agglofit::calibration {

struct Parameter {
  std::string name;                 // e.g. "E_b"
  std::string unit;                 // unit of lo, hi and reported values, e.g. "MPa"
  double to_si = 1.0;               // value [unit] x to_si = value in the scenario's SI key
  std::vector<std::string> paths;   // scenario keys set to the value, e.g. engine.bond.sigma_c_Pa and tau_c_Pa
  double lo = 0.0, hi = 0.0;        // bounds [unit]
  bool log = true;                  // log-uniform transform
  std::vector<std::string> fixes;   // assignments the value needs (e.g. engine.bond.radius_rule="fixed")

  double FromUnit(double u) const;  // u in [0, 1] -> value [unit]
  double ToUnit(double value) const;
  double DerivativeFromUnit(double u) const;  // d value / d u
};

class ParameterSpace {
 public:
  // Each item NAME[:LO:HI[:log|lin]]. NAME is a short name of protocol::FittableSettings() (E_b,
  // sigma_c, tau_c, bond_radius, and every effect parameter as <effect>.<parameter>), whose unit and
  // default bounds it takes, or any dotted scenario key (in its SI unit, bounds required). A setting
  // that follows another (tau_c follows sigma_c) is set with it unless fitted itself. Throws
  // std::invalid_argument naming the item and what was expected.
  static ParameterSpace Make(const std::vector<std::string>& items);
  // The default: E_b in 10-3000 MPa and sigma_c = tau_c in 1-100 MPa, both log.
  static ParameterSpace Default() { return Make({"E_b", "sigma_c"}); }

  std::size_t size() const { return params_.size(); }
  const Parameter& operator[](std::size_t k) const { return params_[k]; }
  Parameter& operator[](std::size_t k) { return params_[k]; }
  // The index of the parameter of this name; size() when it is not fitted.
  std::size_t Find(const std::string& name) const;
  std::vector<double> Values(const std::vector<double>& u) const;
  std::vector<double> Normalised(const std::vector<double>& values) const;
  // Writes the values into a scenario JSON (dotted paths created as needed).
  void Apply(const std::vector<double>& values, nlohmann::json& scenario) const;
  nlohmann::json Describe(const std::vector<double>& values) const;  // {"E_b_MPa": ...}
  std::string Text(const std::vector<double>& values) const;         // "E_b 173.2 MPa, sigma_c 4.217 MPa"

 private:
  std::vector<Parameter> params_;
};

}  // namespace agglofit::calibration
