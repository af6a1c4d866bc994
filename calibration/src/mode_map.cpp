#include "agglofit/calibration/mode_map.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace agglofit::calibration {

namespace {

double FactNumber(const nlohmann::json& facts, const std::string& section, const std::string& key,
                  const std::string& file, const std::string& meaning) {
  const std::string where = file + ": $." + section + "." + key;
  const nlohmann::json* s = facts.contains(section) ? &facts.at(section) : nullptr;
  if (!s || !s->is_object() || !s->contains(key))
    throw std::invalid_argument(where + ": missing; expected a number, " + meaning);
  const nlohmann::json& v = s->at(key);
  if (!v.is_number()) throw std::invalid_argument(where + ": " + v.dump() + " is not a number; expected " + meaning);
  return v.get<double>();
}

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

ModeMap ReadModeMap(const nlohmann::json& facts, const std::string& file) {
  const std::string map = "mode_map_153_MPa";
  ModeMap m;
  m.semi_brittle_below = FactNumber(facts, map, "semi_brittle_below_sigma_c_over_E_b", file, "sigma_c/E_b [-]");
  m.ductile_above = FactNumber(facts, map, "ductile_above_sigma_c_over_E_b", file, "sigma_c/E_b [-]");
  m.brittle_below = FactNumber(facts, map, "brittle_below_sigma_c_over_E_b", file, "sigma_c/E_b [-]");
  m.brittle_E_b_over_E_at_least = FactNumber(facts, map, "brittle_E_b_over_E_at_least", file, "E_b/E [-]");
  if (!facts.contains("table_1") || !facts["table_1"].contains("particles"))
    throw std::invalid_argument(file + ": $.table_1.particles: missing; expected the particles' properties");
  m.particle_E_MPa = FactNumber(facts["table_1"], "particles", "youngs_modulus_MPa", file + ": $.table_1",
                                "the particles' Young's modulus [MPa]");
  return m;
}

std::string MapRegion(const ModeMap& m, double ratio, double eb_over_e) {
  if (eb_over_e >= m.brittle_E_b_over_E_at_least && ratio < m.brittle_below) {
    const std::string e = m.brittle_E_b_over_E_at_least == 1.0 ? "E" : Num(m.brittle_E_b_over_E_at_least) + " E";
    return "brittle (E_b >= " + e + ", sigma_c < " + Num(m.brittle_below) + " E_b)";
  }
  if (ratio < m.semi_brittle_below) return "semi-brittle (sigma_c/E_b < " + Num(m.semi_brittle_below) + ")";
  if (ratio > m.ductile_above) return "ductile (sigma_c/E_b > " + Num(m.ductile_above) + ")";
  return "transition (" + Num(m.semi_brittle_below) + " <= sigma_c/E_b <= " + Num(m.ductile_above) + ")";
}

std::vector<MapPoint> PaperVariantsOnMap(const ModeMap& m, const std::vector<PaperVariant>& variants) {
  std::vector<MapPoint> out;
  for (const PaperVariant& v : variants) out.push_back({v.name, v.mode, v.sigma_c() / v.E_b(), 0.0, v.E_b() / m.particle_E_MPa, 0.0});
  return out;
}

MapPoint FitOnMap(const ModeMap& m, const FitRun& fit, const std::string& name, const std::string& mode) {
  const FittedBond b = FittedBondOf(fit);
  const std::size_t ie = fit.space.Find("E_b"), is = fit.space.Find("sigma_c");
  const double eb = b.E_b, sc = b.sigma_c, se = b.E_b_sd, ss = b.sigma_c_sd;
  const double cov = fit.result.covariance.empty() ? 0.0 : fit.result.covariance[ie][is];
  const double ratio = sc / eb;
  const double ratio_rel_sd = std::sqrt(std::max(0.0, se * se / (eb * eb) + ss * ss / (sc * sc) - 2.0 * cov / (eb * sc)));
  return {name, mode, ratio, ratio * ratio_rel_sd, eb / m.particle_E_MPa, se / m.particle_E_MPa};
}

}  // namespace agglofit::calibration
