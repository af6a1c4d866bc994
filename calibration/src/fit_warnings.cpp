#include "agglofit/calibration/fit_warnings.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace agglofit::calibration {

namespace {

std::string Number(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", x);
  return b;
}

// The fall after the data mean's peak, as a fraction of the peak (0 when the peak is the last point).
double FallAfterPeak(const std::vector<double>& data_mean) {
  const auto peak = std::max_element(data_mean.begin(), data_mean.end());
  if (peak == data_mean.end() || *peak <= 0.0 || peak + 1 == data_mean.end()) return 0.0;
  return 1.0 - *std::min_element(peak + 1, data_mean.end()) / *peak;
}

}  // namespace

bool OnUnbrokenPlateau(const std::vector<double>& data_mean, const std::vector<double>& fitted_mean) {
  if (data_mean.size() != fitted_mean.size())
    throw std::invalid_argument("OnUnbrokenPlateau: the data and the fit differ in length");
  if (data_mean.size() < 3 || FallAfterPeak(data_mean) < kDataBreakFall) return false;
  return std::max_element(fitted_mean.begin(), fitted_mean.end()) + 1 == fitted_mean.end();
}

std::optional<std::string> UnbrokenFitWarning(const std::vector<double>& grid, const std::vector<double>& data_mean,
                                              const std::vector<double>& fitted_mean) {
  if (grid.size() != data_mean.size() || grid.size() != fitted_mean.size())
    throw std::invalid_argument("UnbrokenFitWarning: the grid, the data and the fit differ in length");
  if (!OnUnbrokenPlateau(data_mean, fitted_mean)) return std::nullopt;
  const double fall = FallAfterPeak(data_mean);
  const std::size_t p = static_cast<std::size_t>(std::max_element(data_mean.begin(), data_mean.end()) - data_mean.begin());
  return "the data peak at dL/D = " + Number(grid[p]) + " and fall by " + Number(100.0 * fall) +
         " % after it, but the fitted tablets are still rising at the window's end (dL/D = " + Number(grid.back()) +
         "): the fit sits where the bonds are too strong to break inside the window, a plateau of the cost on "
         "which sigma_c is not determined and which need not be the best fit; a larger "
         "--plateau-restart-evaluations, or --parameters bounds that keep sigma_c below the plateau, may "
         "find a better one";
}

std::vector<std::string> WideSigmaWarnings(const ParameterSpace& space, const FitResult& result) {
  std::vector<std::string> out;
  for (std::size_t k = 0; k < result.values.size() && k < result.sigma.size(); ++k) {
    const double v = result.values[k], s = result.sigma[k];
    if (!std::isfinite(s) || s <= std::abs(v)) continue;
    const std::string unit = space[k].unit.empty() ? "" : " " + space[k].unit;
    out.push_back("the 1-sigma of " + space[k].name + " (" + Number(s) + unit + ") exceeds its value (" + Number(v) +
                  unit + "): the data do not determine it");
  }
  return out;
}

std::optional<std::string> BetterPointWarning(const ParameterSpace& space, const FitResult& result,
                                              const std::vector<const Evaluation*>& evaluated) {
  const Evaluation* best = nullptr;
  for (const Evaluation* e : evaluated)
    if (e && e->ok && e->cost < result.cost && (!best || e->cost < best->cost)) best = e;
  if (!best) return std::nullopt;
  return "a point evaluated outside the fit's search (" + space.Text(best->values) + ", e.g. a slope point of the 1-sigma) costs " +
         Number(best->cost) + ", less than the result's " + Number(result.cost) +
         ": the search stopped short of the best fit; a larger --max-evaluations, or a start near that point, may find it";
}

}  // namespace agglofit::calibration
