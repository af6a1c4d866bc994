#pragma once
// A second local stage for a fit that ended on the plateau of unbroken bonds (fit_warnings.h).
//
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
