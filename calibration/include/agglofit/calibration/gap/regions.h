#pragma once
// Where a fit misses (the gap diagnosis, its first step): the data curve of a diametral test split
// into six regions, and each region's share of the fit's weighted squared residual.
//
// The regions are found from the data mean sigma_1(dL/D) on the fit's grid (x_k, y_k), never from the
// model, so that every candidate effect is judged on the same split. With the peak y_p at index p,
// the slope s_k by central differences (one-sided at the ends) and s_max the largest slope before
// the peak:
//   toe             from the start until the slope first reaches toe_slope x s_max: the curve is
//                   concave up there (a seating toe, a compliant machine, a rough face);
//   linear rise     from there through the steepest point, until the slope falls below
//                   linear_slope x s_max (the tablet's elastic response, set by E_b);
//   pre-peak        from there until sigma_1 first reaches peak_level x y_p (damage: the rise bends);
//   peak            the contiguous points around p with sigma_1 >= peak_level x y_p (the strength,
//                   set by sigma_c);
//   post-peak drop  after the peak until sigma_1 first falls below drop_level x y_p (the failure);
//   residual tail   the rest (what the broken tablet still carries: friction, adhesion, softening).
// A region may be empty (a window that ends at the peak has no drop and no tail). A region with
// fewer than min_points points is still reported, flagged as too few to judge.
#include <string>
#include <vector>

namespace agglofit::calibration::gap {

enum class Region { kToe, kLinearRise, kPrePeak, kPeak, kPostPeakDrop, kResidualTail };
inline constexpr int kRegionCount = 6;
// "toe", "linear_rise", "pre_peak", "peak", "post_peak_drop", "residual_tail".
std::string RegionName(Region r);

struct RegionThresholds {
  double toe_slope = 0.5;     // of the largest slope before the peak
  double linear_slope = 0.7;  // of the largest slope before the peak
  double peak_level = 0.95;   // of the peak
  double drop_level = 0.5;    // of the peak
  int min_points = 3;
};

// The regions as index ranges [begin, end) of the grid, in curve order; empty ones have begin == end.
struct CurveRegions {
  struct Span {
    Region region;
    std::size_t begin = 0, end = 0;
  };
  std::vector<Span> spans;  // all six, in curve order
  std::size_t peak_index = 0;
  Region At(std::size_t k) const;  // the region of grid point k
};

// Throws std::invalid_argument when the curve has fewer than 3 points, or x and y differ in length.
CurveRegions FindRegions(const std::vector<double>& x, const std::vector<double>& y,
                         const RegionThresholds& t = RegionThresholds{});

// One region's part of a misfit. The residuals are weighted, (model - data) / w, as the fit's.
struct RegionMisfit {
  Region region;
  std::size_t points = 0;
  double dLD_from = 0.0, dLD_to = 0.0;
  double share = 0.0;          // of the total squared residual
  double rms = 0.0;            // rms weighted residual in the region
  double mean = 0.0;           // mean weighted residual: > 0 the model is above the data
  double positive_fraction = 0.0;  // of the points where the model is above the data
  bool too_few_points = false;
};

std::vector<RegionMisfit> Localise(const CurveRegions& regions, const std::vector<double>& x,
                                   const std::vector<double>& weighted_residuals,
                                   const RegionThresholds& t = RegionThresholds{});

}  // namespace agglofit::calibration::gap
