#include "agglofit/calibration/plateau_restart.h"

#include <limits>

namespace agglofit::calibration {

PlateauRestart RestartOffThePlateau(Objective& objective, const FitOptions& options, std::size_t budget,
                                    const FitResult& first, const std::vector<std::vector<double>>& evaluated,
                                    const std::function<bool(const Evaluation&)>& on_plateau) {
  PlateauRestart out{first, nullptr};
  if (budget == 0 || !on_plateau(objective.Evaluate(first.values))) return out;
  const std::vector<double>* start = nullptr;
  double best = std::numeric_limits<double>::infinity();
  for (const std::vector<double>& v : evaluated) {
    const Evaluation& e = objective.Evaluate(v);  // evaluated already: from the cache
    if (e.ok && e.cost < best && !on_plateau(e)) {
      best = e.cost;
      start = &v;
    }
  }
  if (!start) return out;
  FitOptions again = options;
  again.method = "ceres";
  again.start = *start;
  again.max_evaluations = budget;
  FitResult second = Fit(objective, again);
  const bool better = second.cost < first.cost;
  out.report = {{"from", objective.space().Describe(*start)},
                {"from_cost", best},
                {"cost_before", first.cost},
                {"cost_after", second.cost},
                {"simulations", second.simulations},
                {"kept", better ? "restart" : "first"}};
  if (better) {
    second.termination = "restarted off the unbroken-bond plateau (cost " + std::to_string(first.cost) +
                         "): " + second.termination;
    second.simulations += first.simulations;
    second.seconds += first.seconds;
    out.result = std::move(second);
  } else {
    out.result.simulations += second.simulations;
    out.result.seconds += second.seconds;
    out.result.evaluations = second.evaluations;
  }
  return out;
}

}  // namespace agglofit::calibration
