#pragma once
// What a finished fit should tell its user about its own result, beyond its numbers:
//  - UnbrokenFitWarning: the data peak and fall inside the window, but the fitted tablets are still
//    rising at its end. The cost has a plateau there (bonds too strong to break in the window: every
//    larger sigma_c gives the same curve), and a local fitter that reaches it stops at its edge. A
//    blind twin at E_b 330, sigma_c 14.5 MPa came back at 199 / 28.4 MPa this way, with a cost of
//    126.6 against the truth's 2.84 (README, "Blind twins").
//  - WideSigmaWarnings: a parameter whose 1-sigma exceeds its value is not determined by the data.
//  - BetterPointWarning: a point evaluated after the fit's search (the slope points of its 1-sigma,
//    or a restart that was not kept) costs less than the result: the search stopped short. The blind
//    twin at 620 / 6.5 MPa ended at a cost of 43.0 while a slope point of its 1-sigma cost 36.9.
#include <optional>
#include <string>
#include <vector>

#include "agglofit/calibration/fitters.h"
#include "agglofit/calibration/parameter_space.h"

namespace agglofit::calibration {

// The fall after the data's peak that counts as a break: 10 % of the peak.
inline constexpr double kDataBreakFall = 0.10;

// Whether the data mean falls by kDataBreakFall of its peak after it while the fitted mean takes its
// largest value at the window's last point (the same grid, any one stress unit).
bool OnUnbrokenPlateau(const std::vector<double>& data_mean, const std::vector<double>& fitted_mean);

// grid [dL/D], data_mean and fitted_mean [any one stress unit], on the same grid. A warning when the
// data mean falls by kDataBreakFall of its peak after it, and the fitted mean takes its largest value
// at the window's last point.
std::optional<std::string> UnbrokenFitWarning(const std::vector<double>& grid, const std::vector<double>& data_mean,
                                              const std::vector<double>& fitted_mean);

// One warning per parameter whose finite 1-sigma exceeds the magnitude of its value.
std::vector<std::string> WideSigmaWarnings(const ParameterSpace& space, const FitResult& result);

// A warning naming the feasible evaluation of lowest cost when it costs less than the result.
std::optional<std::string> BetterPointWarning(const ParameterSpace& space, const FitResult& result,
                                              const std::vector<const Evaluation*>& evaluated);

}  // namespace agglofit::calibration
