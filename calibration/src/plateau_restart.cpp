#include "agglofit/calibration/plateau_restart.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace agglofit::calibration {

std::vector<std::size_t> BondStrengths(const ParameterSpace& space) {
  std::vector<std::size_t> out;
  for (std::size_t k = 0; k < space.size(); ++k) {
    const std::vector<std::string>& paths = space[k].paths;
    if (std::any_of(paths.begin(), paths.end(), [](const std::string& p) {
          return p == "engine.bond.sigma_c_Pa" || p == "engine.bond.tau_c_Pa";
        }))
      out.push_back(k);
  }
  return out;
}

PlateauStart StartOffThePlateau(Objective& objective, const FitOptions& options, std::size_t budget,
                                const std::function<bool(const Evaluation&)>& on_plateau) {
  const ParameterSpace& space = objective.space();
  const std::vector<double> u0 =
      options.start.empty() ? std::vector<double>(space.size(), 0.5) : space.Normalised(options.start);
  const std::vector<double> at = space.Values(u0);  // the point the fit would evaluate first
  PlateauStart out{options.start.empty() ? at : options.start, nullptr};
  const std::vector<std::size_t> strengths = BondStrengths(space);
  if (budget == 0 || strengths.empty()) return out;
  const Evaluation& first = objective.Evaluate(at);
  if (!first.ok || !on_plateau(first)) return out;
  // f: the fraction of each strength's u kept; f = 1 is the start (on the plateau), f = 0 the bounds.
  double unbroken = 1.0, broken = 0.0, best = std::numeric_limits<double>::infinity();
  nlohmann::json points = nlohmann::json::array();
  for (std::size_t i = 0; i < budget; ++i) {
    const double f = 0.5 * (unbroken + broken);
    std::vector<double> u = u0;
    for (const std::size_t k : strengths) u[k] *= f;
    const std::vector<double> values = space.Values(u);
    const Evaluation& e = objective.Evaluate(values);
    const bool breaks = e.ok && !on_plateau(e);
    points.push_back({{"values", space.Describe(values)}, {"cost", e.ok ? nlohmann::json(e.cost) : nullptr}, {"breaks", breaks}});
    // A failed point (no curve) moves the bisection back up, as a breaking one does: it is no start.
    (e.ok && !breaks ? unbroken : broken) = f;
    if (breaks && e.cost < best) {
      best = e.cost;
      out.start = values;
    }
  }
  out.report = {{"from", space.Describe(at)},
                {"from_cost", first.cost},
                {"points", points},
                {"moved", std::isfinite(best)}};
  return out;
}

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
