#include "agglofit/calibration/breakage_mode.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <optional>
#include <stdexcept>
#include <utility>

#include "agglofit/calibration/curve_csv.h"
#include "csv_cells.h"

namespace agglofit::calibration {

namespace {

constexpr double kMarginClamp = 2.0;
constexpr double kFallHigh = 0.9, kFallLow = 0.6;  // the fall-rate levels, fractions of the peak
constexpr double kBandLevel = 0.9;                 // the plateau and roundness level

// Moving average over [x - h, x + h]; near the ends the window is one-sided (what the record has).
std::vector<double> MovingAverage(const std::vector<double>& x, const std::vector<double>& y, double h) {
  std::vector<double> out(y.size());
  std::size_t lo = 0, hi = 0;
  double sum = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    while (hi < x.size() && x[hi] <= x[i] + h) sum += y[hi++];
    while (x[lo] < x[i] - h) sum -= y[lo++];
    out[i] = sum / static_cast<double>(hi - lo);
  }
  return out;
}

// dL/D where y first falls below `level` after index `from` (linear between rows); nullopt if never.
std::optional<double> FallBelow(const std::vector<double>& x, const std::vector<double>& y, std::size_t from,
                                double level) {
  for (std::size_t k = from + 1; k < x.size(); ++k)
    if (y[k] < level) return x[k - 1] + (y[k - 1] - level) / (y[k - 1] - y[k]) * (x[k] - x[k - 1]);
  return std::nullopt;
}

// dL/D where y last rose through `level` before index `to` (the start of the band ending at `to`).
double RiseThrough(const std::vector<double>& x, const std::vector<double>& y, std::size_t to, double level) {
  for (std::size_t k = to; k > 0; --k)
    if (y[k - 1] < level) return x[k - 1] + (level - y[k - 1]) / (y[k] - y[k - 1]) * (x[k] - x[k - 1]);
  return x.front();
}

double SteepestTangent(const std::vector<double>& x, const std::vector<double>& s, std::size_t peak, double chord) {
  double best = 0.0;
  for (std::size_t i = 0; i < peak && x[i] + chord <= x[peak]; ++i)
    best = std::max(best, (Interpolate(x, s, x[i] + chord) - s[i]) / chord);
  // A peak closer to the start than one chord: the secant is the only slope there is.
  return best > 0.0 ? best : (s[peak] - s.front()) / (x[peak] - x.front());
}

double SteepestDrop(const std::vector<double>& x, const std::vector<double>& s, std::size_t peak, double window) {
  double best = 0.0;
  for (std::size_t i = peak; i < x.size(); ++i)
    best = std::max(best, s[i] - Interpolate(x, s, std::min(x[i] + window, x.back())));
  return best / s[peak];
}

double Area(const std::vector<double>& x, const std::vector<double>& y, std::size_t from, std::size_t to) {
  double a = 0.0;
  for (std::size_t k = from + 1; k <= to; ++k) a += 0.5 * (y[k] + y[k - 1]) * (x[k] - x[k - 1]);
  return a;
}

void CheckInput(const Curve& c, const SimulationExtras& e) {
  if (c.dLD.size() < 3 || c.dLD.size() != c.sigma1.size())
    throw CurveError(c.source + ": a breakage mode needs at least 3 points of dL/D and sigma_1");
  for (std::size_t k = 1; k < c.dLD.size(); ++k)
    if (!(c.dLD[k] > c.dLD[k - 1]))
      throw CurveError(c.source + ": dL/D is not increasing at point " + std::to_string(k + 1));
  for (const auto* v : {&e.break_rate_norm, &e.kinetic_energy_ratio})
    if (!v->empty() && v->size() != c.dLD.size())
      throw CurveError(c.source + ": " + std::to_string(v->size()) + " simulation values for " +
                       std::to_string(c.dLD.size()) + " curve points");
}

// A feature that is not a finite number would make every probability NaN: refuse the curve instead.
void CheckFinite(const BreakageFeatures& f, const std::string& source) {
  const std::pair<const char*, std::optional<double>> features[] = {
      {"peak", f.peak_Pa},
      {"drop after peak", f.drop_after_peak},
      {"steepest drop", f.steepest_drop},
      {"fall rate", f.fall_rate},
      {"plateau length", f.plateau_length},
      {"peak roundness", f.peak_roundness},
      {"secant / tangent", f.secant_to_tangent},
      {"energy ratio", f.energy_ratio},
      {"break rate peak", f.break_rate_peak},
      {"break rate sharpness", f.break_rate_sharpness},
      {"kinetic energy jump", f.kinetic_energy_jump}};
  for (const auto& [name, v] : features)
    if (v && !std::isfinite(*v))
      throw CurveError(source + ": unclassifiable: the feature '" + name + "' is " + std::to_string(*v) +
                       ", not a finite number (check the curve and its simulation columns for empty stretches)");
}

void MeasureBreakRate(const std::vector<double>& x, const std::vector<double>& rate, const BreakageRule& rule,
                      BreakageFeatures& f) {
  const auto first = std::find_if(rate.begin(), rate.end(), [](double r) { return r > 0.0; });
  if (first == rate.end()) {
    f.break_rate_peak = 0.0;  // no bond broke: no failure event at all
    return;
  }
  const std::vector<double> smooth = MovingAverage(x, rate, rule.break_rate_half_width);
  f.break_rate_peak = *std::max_element(smooth.begin(), smooth.end());
  const auto last = std::find_if(rate.rbegin(), rate.rend(), [](double r) { return r > 0.0; }).base();
  double sum = 0.0;
  for (auto it = first; it != last; ++it) sum += *it;
  f.break_rate_sharpness = *f.break_rate_peak / (sum / static_cast<double>(last - first));
}

void MeasureEnergyJump(const std::vector<double>& x, const std::vector<double>& ke, const BreakageRule& rule,
                       BreakageFeatures& f) {
  const double w = rule.energy_window, xp = f.peak_dLD;
  if (xp - w < x.front() || xp + w > x.back()) return;
  const std::vector<double> smooth = MovingAverage(x, ke, rule.smoothing_half_width);
  const double before = Interpolate(x, smooth, xp - w), at = Interpolate(x, smooth, xp),
               after = Interpolate(x, smooth, xp + w);
  if (before > 0.0 && at > 0.0 && after > 0.0) f.kinetic_energy_jump = std::log(after / at) - std::log(at / before);
}

double Term(double value, double threshold, double scale) {
  return std::clamp((value - threshold) / scale, -kMarginClamp, kMarginClamp);
}

double Mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double t : v) s += t;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

double FailureMargin(const BreakageFeatures& f, const BreakageRule& rule) {
  // Still rising at the end: not failed, with a confidence that grows with how far the record went.
  if (f.peak_at_end) return -kMarginClamp * std::min(1.0, f.record_end_dLD / rule.conclusive_record);
  std::vector<double> terms{Term(f.steepest_drop, rule.failure_drop, rule.failure_drop_scale),
                            -Term(f.plateau_length, rule.plateau_length, rule.plateau_length_scale)};
  if (f.break_rate_peak)
    terms.push_back(Term(*f.break_rate_peak, rule.failure_break_rate, rule.failure_break_rate_scale));
  return Mean(terms);
}

double BrittlenessMargin(const BreakageFeatures& f, const BreakageRule& rule) {
  std::vector<double> terms{Term(f.steepest_drop, rule.brittle_drop, rule.brittle_drop_scale),
                            -Term(f.peak_roundness, rule.brittle_roundness, rule.brittle_roundness_scale)};
  if (f.fall_rate) terms.push_back(Term(*f.fall_rate, rule.brittle_fall_rate, rule.brittle_fall_rate_scale));
  if (f.kinetic_energy_jump)
    terms.push_back(Term(*f.kinetic_energy_jump, rule.brittle_energy_jump, rule.brittle_energy_jump_scale));
  return Mean(terms);
}

double Logistic(double z) { return 1.0 / (1.0 + std::exp(-z)); }

BreakageMode MostProbable(double p_brittle, double p_semi_brittle, double p_ductile) {
  return p_ductile >= std::max(p_brittle, p_semi_brittle) ? BreakageMode::kDuctile
         : p_brittle > p_semi_brittle                     ? BreakageMode::kBrittle
                                                          : BreakageMode::kSemiBrittle;
}

}  // namespace

std::string_view ToString(BreakageMode mode) {
  switch (mode) {
    case BreakageMode::kBrittle: return "brittle";
    case BreakageMode::kSemiBrittle: return "semi-brittle";
    case BreakageMode::kDuctile: return "ductile";
  }
  return "?";
}

BreakageFeatures MeasureBreakageFeatures(const Curve& curve, const SimulationExtras& extras, const BreakageRule& rule) {
  CheckInput(curve, extras);
  const std::vector<double>& x = curve.dLD;
  const std::vector<double> s = MovingAverage(x, curve.sigma1, rule.smoothing_half_width);
  const std::size_t peak = static_cast<std::size_t>(std::max_element(s.begin(), s.end()) - s.begin());
  BreakageFeatures f;
  f.peak_Pa = s[peak];
  if (!(f.peak_Pa > 0.0)) throw CurveError(curve.source + ": sigma_1 never rises above zero");
  if (peak == 0) {
    std::ostringstream m;
    m << curve.source << ": unclassifiable: the (smoothed) peak sigma_1 " << f.peak_Pa / 1e6
      << " MPa is at the first point, dL/D " << x.front()
      << "; with no rise before it the steepest tangent, the roundness and the secant of the peak do not exist; "
         "expected a curve that rises to its peak (is the loading part missing?)";
    throw CurveError(m.str());
  }
  f.peak_dLD = x[peak];
  f.record_end_dLD = x.back();
  f.peak_at_end = x.back() - x[peak] <= rule.end_window;
  f.drop_after_peak = (f.peak_Pa - Interpolate(x, s, std::min(x[peak] + rule.drop_window, x.back()))) / f.peak_Pa;
  f.steepest_drop = SteepestDrop(x, s, peak, rule.drop_window);

  const double band_start = RiseThrough(x, s, peak, kBandLevel * f.peak_Pa);
  const std::optional<double> band_end = FallBelow(x, s, peak, kBandLevel * f.peak_Pa);
  f.plateau_length = band_end.value_or(x.back()) - band_start;
  if (band_end) {
    const std::size_t after = static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), *band_end) - x.begin());
    const std::optional<double> low = FallBelow(x, s, after - 1, kFallLow * f.peak_Pa);
    if (low && *low > *band_end) f.fall_rate = (kFallHigh - kFallLow) * rule.drop_window / (*low - *band_end);
  }

  const double tangent = SteepestTangent(x, s, peak, rule.tangent_window);
  f.peak_roundness = (x[peak] - band_start) / ((1.0 - kBandLevel) * f.peak_Pa / tangent);
  // From the first raw point: the one-sided average at the start would bias the secant low.
  f.secant_to_tangent = (f.peak_Pa - curve.sigma1.front()) / (x[peak] - x.front()) / tangent;
  const double pre = Area(x, curve.sigma1, 0, peak);
  f.energy_ratio = pre > 0.0 ? Area(x, curve.sigma1, peak, x.size() - 1) / pre : 0.0;

  if (!extras.break_rate_norm.empty()) MeasureBreakRate(x, extras.break_rate_norm, rule, f);
  if (!extras.kinetic_energy_ratio.empty()) MeasureEnergyJump(x, extras.kinetic_energy_ratio, rule, f);
  CheckFinite(f, curve.source);
  return f;
}

BreakageClassification ClassifyBreakage(const BreakageFeatures& features, const BreakageRule& rule) {
  BreakageClassification c;
  c.features = features;
  c.failure_margin = FailureMargin(features, rule);
  c.brittleness_margin = BrittlenessMargin(features, rule);
  c.conclusive = !features.peak_at_end || features.record_end_dLD >= rule.conclusive_record;
  const double p_fail = Logistic(rule.gain * c.failure_margin);
  const double p_brittle_if_failed = Logistic(rule.gain * c.brittleness_margin);
  c.p_brittle = p_fail * p_brittle_if_failed;
  c.p_semi_brittle = p_fail * (1.0 - p_brittle_if_failed);
  c.p_ductile = 1.0 - p_fail;
  c.mode = MostProbable(c.p_brittle, c.p_semi_brittle, c.p_ductile);
  return c;
}

EnsembleClassification CombineClassifications(const std::vector<BreakageClassification>& each) {
  if (each.empty()) throw std::invalid_argument("CombineClassifications: no classification to combine");
  EnsembleClassification e;
  e.curves = each.size();
  for (const BreakageClassification& c : each) {
    e.p_brittle += c.p_brittle / static_cast<double>(e.curves);
    e.p_semi_brittle += c.p_semi_brittle / static_cast<double>(e.curves);
    e.p_ductile += c.p_ductile / static_cast<double>(e.curves);
  }
  e.mode = MostProbable(e.p_brittle, e.p_semi_brittle, e.p_ductile);
  return e;
}

BreakageClassification ClassifyBreakage(const Curve& curve, const SimulationExtras& extras, const BreakageRule& rule) {
  return ClassifyBreakage(MeasureBreakageFeatures(curve, extras, rule), rule);
}

namespace {

double ParseCell(const std::vector<std::string>& cells, int column, const std::string& name, const std::string& path,
                 std::size_t line_no) {
  const std::string where = detail::Where(path, line_no, name);
  if (static_cast<std::size_t>(column) >= cells.size()) throw CurveError(where + ": missing");
  return detail::ParseNumber(cells[static_cast<std::size_t>(column)], where);
}

}  // namespace

SimulationExtras ReadSimulationExtras(const std::string& path) {
  std::ifstream in = detail::OpenCsvFile(path);
  std::string line;
  std::size_t line_no = 0;
  std::vector<std::string> header;
  while (header.empty() && std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line[0] != '#') header = detail::SplitCsv(line);
  }
  auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  };
  const int c_rate = column(curve_column::kBreakRate), c_ke = column(curve_column::kKineticEnergyRatio);
  SimulationExtras e;
  if (column(curve_column::kReplicate) >= 0 || (c_rate < 0 && c_ke < 0)) return e;
  while (std::getline(in, line)) {
    ++line_no;
    if (detail::SkippedRow(line)) continue;
    const std::vector<std::string> cells = detail::SplitCsv(line);
    if (c_rate >= 0) e.break_rate_norm.push_back(ParseCell(cells, c_rate, curve_column::kBreakRate, path, line_no));
    if (c_ke >= 0) e.kinetic_energy_ratio.push_back(ParseCell(cells, c_ke, curve_column::kKineticEnergyRatio, path, line_no));
  }
  return e;
}

}  // namespace agglofit::calibration
