#pragma once
// The plateau of unbroken bonds (fit_warnings.h), before and after a fit: a start moved off it, and a
// second local stage for a fit that ended on it.
//
// The start. From a point on the plateau no parameter's slope leads off it (sigma_c has none, and
// E_b's points the wrong way: stiffer unbroken bonds rise further above the data's fall). The blind
// twin at E_b 620, sigma_c 6.5 MPa (README, "Blind twins"): the box's centre (173 / 10 MPa) was on it,
// and 20 Levenberg-Marquardt evaluations walked sigma_c down to 5.6 MPa without leaving it. So, when
// the start is on the plateau, the bond strengths alone are lowered first, by a bisection in u between
// the start and their lower bounds (which break every bond early), and the fit starts from the
// cheapest point that breaks inside the window.
//
// The restart.
// Where the data break inside the window, every simulated point whose bonds are too strong to break
// there gives nearly the same curve, and that plateau can cost less than most breaking points while
// the best fit lies in a narrow valley among the breaking ones. The blind twin at E_b 330, sigma_c
// 14.5 MPa (README, "Blind twins"): the centre of the box broke at cost 222, the plateau cost 127-146,
// the truth 2.8; NLopt's first sweep put its best point on the plateau and BOBYQA stayed there.
// The valley runs diagonally to the axes (sigma_c ~ E_b^0.6 from the centre of the box to the
// truth), so the restart is a Levenberg-Marquardt descent (Ceres) from the best evaluated point that
// breaks: its Gauss-Newton step follows the residuals' Jacobian along the valley, where a quadratic
// model built from steps along the axes sees only the valley's walls (BOBYQA restarted from the same
// point went to lower E_b, away from the truth; the descent reached 303 / 14.50 MPa, cost 9.1). It
// runs on a budget of its own; the better of the two results is kept.
#include <nlohmann/json.hpp>

#include <functional>
#include <vector>

#include "agglofit/calibration/fitters.h"
#include "agglofit/calibration/objective.h"

namespace agglofit::calibration {

// The parameters that set a bond strength (their scenario keys include the bond's sigma_c or tau_c).
std::vector<std::size_t> BondStrengths(const ParameterSpace& space);

struct PlateauStart {
  std::vector<double> start;  // values [unit] the fit starts from: `options.start` (or the box's centre) unless moved
  nlohmann::json report;      // {"from", "points": [{values, "cost", "breaks"}], "moved"}; null when not run
};

// Evaluates the start; when it is on the plateau, lowers the bond strengths (all by one fraction of
// their distance in u to their lower bounds, bisected: 1/2 first, then halfway towards the last point
// that broke or stayed unbroken) on at most `budget` evaluations, and returns the cheapest point that
// breaks. The start is kept when it is off the plateau, when no point breaks, or with budget 0 or no
// bond strength fitted.
PlateauStart StartOffThePlateau(Objective& objective, const FitOptions& options, std::size_t budget,
                                const std::function<bool(const Evaluation&)>& on_plateau);

struct PlateauRestart {
  FitResult result;      // the kept one
  nlohmann::json report; // {"from", "from_cost", "cost_before", "cost_after", "simulations", "kept"}; null when not run
};

// `first` is the finished fit, `evaluated` the points the objective has evaluated (values [unit]),
// `on_plateau` whether an evaluation's tablets stay unbroken where the data break. Runs the restart
// only when first's best point is on the plateau and some evaluated point is not; budget 0: never.
PlateauRestart RestartOffThePlateau(Objective& objective, const FitOptions& options, std::size_t budget,
                                    const FitResult& first, const std::vector<std::vector<double>>& evaluated,
                                    const std::function<bool(const Evaluation&)>& on_plateau);

}  // namespace agglofit::calibration
