// The restart off the plateau (plateau_restart.h) on an objective known in closed form (no DEM): a
// flat plateau above a line in u, where the "tablets" stay unbroken, and below it a narrow quadratic
// valley with its minimum at a known point.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <vector>

#include "agglofit/calibration/plateau_restart.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::calibration;

// u = (a, b), the normalised E_b and sigma_c. On the plateau (b > 0.7) every point costs 100 (one
// residual of 10). Below it the residuals are (b - 0.5 a - 0.3) / 0.002 and 50 (a - 0.7): a narrow
// valley with its minimum, 0, at a = 0.7, b = 0.65, and a rim above the plateau's cost (the centre
// (0.5, 0.5) costs 725), as on the blind twin at 330 / 14.5 MPa.
class PlateauObjective final : public Objective {
 public:
  PlateauObjective() : space_(ParameterSpace::Default()) {}
  static bool OnPlateau(double b) { return b > 0.7; }
  const Evaluation& Evaluate(const std::vector<double>& values) override {
    auto it = cache_.find(values);
    if (it != cache_.end()) return it->second;
    const std::vector<double> u = space_.Normalised(values);
    Evaluation e;
    e.values = values;
    e.ok = true;
    if (OnPlateau(u[1])) {
      e.residuals = {10.0, 0.0};
    } else {
      e.residuals = {(u[1] - 0.5 * u[0] - 0.3) / 0.002, 50.0 * (u[0] - 0.7)};
    }
    for (double r : e.residuals) e.cost += r * r;
    asked_.push_back(values);
    return cache_.emplace(values, e).first->second;
  }
  bool Cached(const std::vector<double>& values) const override { return cache_.count(values) > 0; }
  bool Asked(const std::vector<double>& values) const override { return Cached(values); }
  std::size_t asked() const override { return cache_.size(); }
  std::size_t residual_count() const override { return 2; }
  std::size_t simulations() const override { return cache_.size(); }
  std::size_t evaluations() const override { return cache_.size(); }
  const ParameterSpace& space() const override { return space_; }
  std::optional<Eigen::MatrixXd> PackingScatter(const Evaluation&) const override { return std::nullopt; }
  std::vector<bool> AfterPeak() const override { return {false, false}; }
  std::vector<std::vector<double>> asked_values() const { return asked_; }
  bool Trapped(const Evaluation& e) const { return OnPlateau(space_.Normalised(e.values)[1]); }

 private:
  ParameterSpace space_;
  std::map<std::vector<double>, Evaluation> cache_;
  std::vector<std::vector<double>> asked_;
};

FitOptions Options() {
  FitOptions o;
  o.max_evaluations = 20;
  return o;
}

// NLopt from the point u, with no global stage and small first steps.
FitOptions From(const PlateauObjective& o, std::vector<double> u) {
  FitOptions f = Options();
  f.method = "nlopt";
  f.start = o.space().Values(u);
  f.global_evaluations = 0;
  f.initial_step = 0.05;
  return f;
}

TEST(PlateauRestart, AFitOnThePlateauRestartsFromTheBestBreakingPointAndReachesTheValley) {
  PlateauObjective o;
  const auto trapped = [&o](const Evaluation& e) { return o.Trapped(e); };
  // Started on the plateau, the first fit cannot leave it: every point around it costs the same.
  const FitResult first = Fit(o, From(o, {0.5, 0.9}));
  ASSERT_TRUE(o.Trapped(o.Evaluate(first.values))) << "the first fit left the plateau by itself";
  // Seed a breaking point, as the global sweep of a real fit does (the centre of the box).
  (void)o.Evaluate(o.space().Values({0.5, 0.5}));
  const PlateauRestart r = RestartOffThePlateau(o, Options(), 30, first, o.asked_values(), trapped);
  ASSERT_FALSE(r.report.is_null());
  EXPECT_EQ(r.report.at("kept"), "restart");
  const std::vector<double> u = o.space().Normalised(r.result.values);
  EXPECT_NEAR(u[0], 0.7, 0.02);
  EXPECT_NEAR(u[1], 0.65, 0.02);
  EXPECT_LT(r.result.cost, first.cost);
}

TEST(PlateauRestart, NoRestartOffThePlateauOrWithoutABreakingPointOrBudget) {
  PlateauObjective o;
  const auto trapped = [&o](const Evaluation& e) { return o.Trapped(e); };
  const FitResult off = Fit(o, From(o, {0.6, 0.6}));  // from a point of the valley's floor
  ASSERT_FALSE(o.Trapped(o.Evaluate(off.values)));
  EXPECT_TRUE(RestartOffThePlateau(o, Options(), 30, off, o.asked_values(), trapped).report.is_null());

  PlateauObjective p;
  const auto trapped_p = [&p](const Evaluation& e) { return p.Trapped(e); };
  const FitResult first = Fit(p, From(p, {0.5, 0.9}));
  ASSERT_TRUE(p.Trapped(p.Evaluate(first.values)));
  EXPECT_TRUE(RestartOffThePlateau(p, Options(), 0, first, p.asked_values(), trapped_p).report.is_null());
  // Every evaluated point is on the plateau: nowhere to restart from.
  EXPECT_TRUE(RestartOffThePlateau(p, Options(), 30, first, p.asked_values(), trapped_p).report.is_null());
}

}  // namespace
}  // namespace agglofit::testing
