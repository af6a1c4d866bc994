#include "agglofit/calibration/breakage_rule.h"

#include <array>
#include <cmath>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <utility>

#include "agglofit/engine/input_file.h"
#include "agglofit/engine/model_config.h"

namespace agglofit::calibration {

namespace {

struct Field {
  std::string_view name;
  double BreakageRule::*member;
  bool positive;  // windows and scales: a zero or negative one has no meaning
};

// Every field of BreakageRule, once: the writer and the reader both go through this list.
constexpr std::array<Field, 21> kFields{{
    {"smoothing_half_width", &BreakageRule::smoothing_half_width, true},
    {"drop_window", &BreakageRule::drop_window, true},
    {"tangent_window", &BreakageRule::tangent_window, true},
    {"energy_window", &BreakageRule::energy_window, true},
    {"break_rate_half_width", &BreakageRule::break_rate_half_width, true},
    {"end_window", &BreakageRule::end_window, true},
    {"failure_drop", &BreakageRule::failure_drop, false},
    {"failure_drop_scale", &BreakageRule::failure_drop_scale, true},
    {"plateau_length", &BreakageRule::plateau_length, false},
    {"plateau_length_scale", &BreakageRule::plateau_length_scale, true},
    {"failure_break_rate", &BreakageRule::failure_break_rate, false},
    {"failure_break_rate_scale", &BreakageRule::failure_break_rate_scale, true},
    {"conclusive_record", &BreakageRule::conclusive_record, true},
    {"brittle_drop", &BreakageRule::brittle_drop, false},
    {"brittle_drop_scale", &BreakageRule::brittle_drop_scale, true},
    {"brittle_fall_rate", &BreakageRule::brittle_fall_rate, false},
    {"brittle_fall_rate_scale", &BreakageRule::brittle_fall_rate_scale, true},
    {"brittle_roundness", &BreakageRule::brittle_roundness, false},
    {"brittle_roundness_scale", &BreakageRule::brittle_roundness_scale, true},
    {"brittle_energy_jump", &BreakageRule::brittle_energy_jump, false},
    {"brittle_energy_jump_scale", &BreakageRule::brittle_energy_jump_scale, true},
}};
static_assert(sizeof(BreakageRule) == (kFields.size() + 1) * sizeof(double),
              "a BreakageRule field is missing from kFields (the +1 is gain, read apart)");

// The brittleness terms: the feature, its threshold and scale in the rule.
struct BrittlenessTerm {
  std::string_view name;
  std::function<std::optional<double>(const BreakageFeatures&)> value;
  double BreakageRule::*threshold;
  double BreakageRule::*scale;
  double direction;  // +1: larger on brittle curves; -1: smaller (BrittlenessMargin's sign)
};

const std::array<BrittlenessTerm, 4>& BrittlenessTerms() {
  static const std::array<BrittlenessTerm, 4> terms{{
      {"steepest_drop", [](const BreakageFeatures& f) { return std::optional<double>(f.steepest_drop); },
       &BreakageRule::brittle_drop, &BreakageRule::brittle_drop_scale, +1.0},
      {"fall_rate", [](const BreakageFeatures& f) { return f.fall_rate; }, &BreakageRule::brittle_fall_rate,
       &BreakageRule::brittle_fall_rate_scale, +1.0},
      {"peak_roundness", [](const BreakageFeatures& f) { return std::optional<double>(f.peak_roundness); },
       &BreakageRule::brittle_roundness, &BreakageRule::brittle_roundness_scale, -1.0},
      {"kinetic_energy_jump", [](const BreakageFeatures& f) { return f.kinetic_energy_jump; },
       &BreakageRule::brittle_energy_jump, &BreakageRule::brittle_energy_jump_scale, +1.0},
  }};
  return terms;
}

std::vector<double> Measured(const std::vector<BreakageFeatures>& curves, const BrittlenessTerm& t) {
  std::vector<double> out;
  for (const BreakageFeatures& f : curves)
    if (const std::optional<double> v = t.value(f)) out.push_back(*v);
  return out;
}

std::pair<double, double> MeanAndVariance(const std::vector<double>& v) {
  double mean = 0.0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  double ss = 0.0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return {mean, ss / static_cast<double>(v.size() - 1)};
}

}  // namespace

nlohmann::json BreakageRuleToJson(const BreakageRule& rule) {
  nlohmann::json j = nlohmann::json::object();
  for (const Field& f : kFields) j[std::string(f.name)] = rule.*f.member;
  j["gain"] = rule.gain;
  return j;
}

BreakageRule BreakageRuleFromJson(const nlohmann::json& j, const std::string& file) {
  if (!j.is_object()) throw std::invalid_argument(file + ": a breakage rule is a JSON object of thresholds by name");
  BreakageRule rule;
  for (const auto& [key, value] : j.items()) {
    if (key == "training") continue;  // provenance, for the reader of the file
    const Field* field = nullptr;
    for (const Field& f : kFields)
      if (f.name == key) field = &f;
    const bool is_gain = key == "gain";
    if (!field && !is_gain)
      throw std::invalid_argument(file + ": $." + key + ": not a field of the breakage rule (see calibration/breakage_mode.h)");
    const bool positive = is_gain || field->positive;
    if (!value.is_number() || !std::isfinite(value.get<double>()) || (positive && value.get<double>() <= 0.0))
      throw std::invalid_argument(file + ": $." + key + ": got " + engine::QuoteForMessage(value.dump()) + "; expected a " +
                                  (positive ? "positive " : "finite ") + "number");
    (is_gain ? rule.gain : rule.*field->member) = value.get<double>();
  }
  return rule;
}

BreakageRule ReadBreakageRule(const std::string& path) { return BreakageRuleFromJson(engine::ReadJsonFile(path), path); }

CentredRule CentreBrittleness(const std::vector<BreakageFeatures>& brittle,
                              const std::vector<BreakageFeatures>& semi_brittle, const BreakageRule& base) {
  CentredRule out{base, {}};
  for (const BrittlenessTerm& t : BrittlenessTerms()) {
    const std::vector<double> b = Measured(brittle, t), s = Measured(semi_brittle, t);
    if (b.size() < 2 || s.size() < 2)
      throw std::invalid_argument("the brittleness feature " + std::string(t.name) + " is measured on " +
                                  std::to_string(b.size()) + " brittle and " + std::to_string(s.size()) +
                                  " semi-brittle exemplars; a threshold needs at least 2 of each");
    const auto [mb, vb] = MeanAndVariance(b);
    const auto [ms, vs] = MeanAndVariance(s);
    const double sd = std::sqrt(0.5 * (vb + vs));
    if (!(sd > 0.0))
      throw std::invalid_argument("the brittleness feature " + std::string(t.name) +
                                  " has the same value on every exemplar: no scale to set");
    out.rule.*t.threshold = 0.5 * (mb + ms);
    out.rule.*t.scale = sd;
    out.features.push_back(
        {std::string(t.name), b.size(), s.size(), mb, ms, sd, (mb - ms) / sd, t.direction * (mb - ms) > 0.0});
  }
  return out;
}

}  // namespace agglofit::calibration
