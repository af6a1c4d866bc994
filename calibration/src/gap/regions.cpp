#include "agglofit/calibration/gap/regions.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace agglofit::calibration::gap {

std::string RegionName(Region r) {
  switch (r) {
    case Region::kToe: return "toe";
    case Region::kLinearRise: return "linear_rise";
    case Region::kPrePeak: return "pre_peak";
    case Region::kPeak: return "peak";
    case Region::kPostPeakDrop: return "post_peak_drop";
    case Region::kResidualTail: return "residual_tail";
  }
  return "?";
}

Region CurveRegions::At(std::size_t k) const {
  for (const Span& s : spans)
    if (k >= s.begin && k < s.end) return s.region;
  throw std::out_of_range("grid point " + std::to_string(k) + " is in no region");
}

CurveRegions FindRegions(const std::vector<double>& x, const std::vector<double>& y, const RegionThresholds& t) {
  const std::size_t n = y.size();
  if (x.size() != n) throw std::invalid_argument("FindRegions: x and y differ in length");
  if (n < 3) throw std::invalid_argument("FindRegions: a curve of fewer than 3 points has no regions");
  const std::size_t p = static_cast<std::size_t>(std::max_element(y.begin(), y.end()) - y.begin());
  const double yp = y[p];
  auto slope = [&](std::size_t k) {
    const std::size_t a = k == 0 ? 0 : k - 1, b = k + 1 == n ? k : k + 1;
    return (y[b] - y[a]) / (x[b] - x[a]);
  };
  double s_max = 0.0;
  std::size_t steepest = 0;
  for (std::size_t k = 0; k < p; ++k)
    if (slope(k) > s_max) s_max = slope(k), steepest = k;

  // Walk the rise: toe until the slope reaches toe_slope s_max, linear through the steepest point
  // while the slope stays above linear_slope s_max, pre-peak until sigma_1 reaches the peak level. The peak region starts at the
  // first point at the peak level whatever the slope.
  std::size_t peak_begin = p;
  while (peak_begin > 0 && y[peak_begin - 1] >= t.peak_level * yp) --peak_begin;
  std::size_t toe_end = 0;
  while (toe_end < peak_begin && slope(toe_end) < t.toe_slope * s_max) ++toe_end;
  std::size_t linear_end = std::max(toe_end, std::min(steepest, peak_begin));
  while (linear_end < peak_begin && slope(linear_end) >= t.linear_slope * s_max) ++linear_end;
  std::size_t peak_end = p + 1;
  while (peak_end < n && y[peak_end] >= t.peak_level * yp) ++peak_end;
  std::size_t drop_end = peak_end;
  while (drop_end < n && y[drop_end] >= t.drop_level * yp) ++drop_end;

  CurveRegions r;
  r.peak_index = p;
  r.spans = {{Region::kToe, 0, toe_end},
             {Region::kLinearRise, toe_end, linear_end},
             {Region::kPrePeak, linear_end, peak_begin},
             {Region::kPeak, peak_begin, peak_end},
             {Region::kPostPeakDrop, peak_end, drop_end},
             {Region::kResidualTail, drop_end, n}};
  return r;
}

std::vector<RegionMisfit> Localise(const CurveRegions& regions, const std::vector<double>& x,
                                   const std::vector<double>& r, const RegionThresholds& t) {
  if (x.size() != r.size()) throw std::invalid_argument("Localise: grid and residuals differ in length");
  double total = 0.0;
  for (double v : r) total += v * v;
  std::vector<RegionMisfit> out;
  for (const CurveRegions::Span& s : regions.spans) {
    if (s.end > r.size()) throw std::invalid_argument("Localise: the regions reach beyond the residuals");
    RegionMisfit m;
    m.region = s.region;
    m.points = s.end - s.begin;
    m.too_few_points = static_cast<int>(m.points) < t.min_points;
    if (m.points > 0) {
      m.dLD_from = x[s.begin];
      m.dLD_to = x[s.end - 1];
      double ss = 0.0, sum = 0.0;
      std::size_t above = 0;
      for (std::size_t k = s.begin; k < s.end; ++k) {
        ss += r[k] * r[k];
        sum += r[k];
        above += r[k] > 0.0;
      }
      m.share = total > 0.0 ? ss / total : 0.0;
      m.rms = std::sqrt(ss / static_cast<double>(m.points));
      m.mean = sum / static_cast<double>(m.points);
      m.positive_fraction = static_cast<double>(above) / static_cast<double>(m.points);
    }
    out.push_back(m);
  }
  return out;
}

}  // namespace agglofit::calibration::gap
