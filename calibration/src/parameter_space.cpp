#include "agglofit/calibration/parameter_space.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "agglofit/protocol/fittable_settings.h"
#include "agglofit/protocol/scenario.h"
#include "csv_cells.h"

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

namespace {

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t at = s.find(sep, start);
    out.push_back(s.substr(start, at == std::string::npos ? std::string::npos : at - start));
    if (at == std::string::npos) return out;
    start = at + 1;
  }
}

double Bound(const std::string& item, const std::string& text) {
  const std::optional<double> v = detail::WholeNumber(text);
  if (!v || !std::isfinite(*v))
    throw std::invalid_argument("fit parameter '" + item + "': bound '" + text + "' is not a number");
  return *v;
}

}  // namespace

ParameterSpace ParameterSpace::Make(const std::vector<std::string>& items) {
  const std::vector<protocol::FittableSetting> known = protocol::FittableSettings();
  auto find_known = [&](const std::string& name) -> const protocol::FittableSetting* {
    for (const auto& k : known)
      if (k.name == name || k.key == name) return &k;
    return nullptr;
  };
  ParameterSpace s;
  std::vector<std::string> fitted_keys;
  for (const std::string& item : items) {
    const std::vector<std::string> f = Split(item, ':');
    if (f.size() != 1 && f.size() != 3 && f.size() != 4)
      throw std::invalid_argument("fit parameter '" + item + "': expected NAME, NAME:LO:HI or NAME:LO:HI:log|lin");
    Parameter p;
    if (const protocol::FittableSetting* k = find_known(f[0])) {
      p = {k->name, k->unit, k->to_si, {k->key}, k->lo, k->hi, k->log, k->fixes};
    } else if (f[0].find('.') != std::string::npos && f.size() >= 3) {
      p = {f[0], "SI", 1.0, {f[0]}, 0.0, 0.0, false, {}};
    } else {
      std::string names;
      for (const auto& k : known) names += (names.empty() ? "" : ", ") + k.name;
      throw std::invalid_argument("unknown fit parameter '" + f[0] + "'; known: " + names +
                                  "; or a dotted scenario key with bounds, e.g. engine.contact.friction:0.2:0.8:lin");
    }
    if (f.size() >= 3) p.lo = Bound(item, f[1]), p.hi = Bound(item, f[2]);
    if (f.size() == 4) {
      if (f[3] != "log" && f[3] != "lin")
        throw std::invalid_argument("fit parameter '" + item + "': scale '" + f[3] + "', expected log or lin");
      p.log = f[3] == "log";
    }
    if (!(p.lo < p.hi)) throw std::invalid_argument("fit parameter '" + item + "': expected lo < hi");
    if (p.log && !(p.lo > 0.0)) throw std::invalid_argument("fit parameter '" + item + "': a log scale needs lo > 0");
    if (s.Find(p.name) != s.size()) throw std::invalid_argument("fit parameter '" + p.name + "' is given twice");
    fitted_keys.push_back(p.paths[0]);
    s.params_.push_back(std::move(p));
  }
  // Settings that follow a fitted one (tau_c = sigma_c) are set with it, unless fitted themselves.
  for (const auto& k : known) {
    if (k.follows.empty() || std::find(fitted_keys.begin(), fitted_keys.end(), k.key) != fitted_keys.end()) continue;
    if (const std::size_t leader = s.Find(k.follows); leader != s.size()) s.params_[leader].paths.push_back(k.key);
  }
  return s;
}

std::size_t ParameterSpace::Find(const std::string& name) const {
  for (std::size_t k = 0; k < params_.size(); ++k)
    if (params_[k].name == name) return k;
  return params_.size();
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
    for (const std::string& fix : params_[k].fixes) protocol::ApplyOverride(scenario, fix);
  }
}

nlohmann::json ParameterSpace::Describe(const std::vector<double>& values) const {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t k = 0; k < params_.size(); ++k) j[params_[k].name + "_" + params_[k].unit] = values[k];
  return j;
}

std::string ParameterSpace::Text(const std::vector<double>& values) const {
  std::ostringstream s;
  s.precision(4);
  for (std::size_t k = 0; k < params_.size() && k < values.size(); ++k)
    s << (k ? ", " : "") << params_[k].name << " " << values[k] << (params_[k].unit.empty() ? "" : " " + params_[k].unit);
  return s.str();
}

}  // namespace agglofit::calibration
