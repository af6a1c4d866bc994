// The start and the restart off the plateau (plateau_restart.h) on an objective known in closed form (no DEM): a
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
  // plateau_above: where the plateau begins in b (below 0: everywhere).
  explicit PlateauObjective(double plateau_above = 0.7) : space_(ParameterSpace::Default()), above_(plateau_above) {}
  bool OnPlateau(double b) const { return b > above_; }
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
  double above_;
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

TEST(PlateauStart, TheBondStrengthsAreTheParametersThatSetSigmaCOrTauC) {
  EXPECT_EQ(BondStrengths(ParameterSpace::Default()), (std::vector<std::size_t>{1}));
  EXPECT_EQ(BondStrengths(ParameterSpace::Make({"tau_c", "E_b", "sigma_c"})), (std::vector<std::size_t>{0, 2}));
  EXPECT_TRUE(BondStrengths(ParameterSpace::Make({"E_b", "bond_radius"})).empty());
}

TEST(PlateauStart, AStartOnThePlateauLowersOnlyTheStrengthAndTheFitFromThereReachesTheValley) {
  PlateauObjective o;
  const auto trapped = [&o](const Evaluation& e) { return o.Trapped(e); };
  FitOptions ceres = Options();
  ceres.start = o.space().Values({0.5, 0.9});
  // Without the move the descent stays where it started: every residual is flat there.
  PlateauObjective plain;
  const FitResult stuck = Fit(plain, ceres);
  ASSERT_TRUE(plain.Trapped(plain.Evaluate(stuck.values)));

  const PlateauStart s = StartOffThePlateau(o, ceres, 4, trapped);
  ASSERT_FALSE(s.report.is_null());
  EXPECT_TRUE(s.report.at("moved").get<bool>());
  // The bisection in the kept fraction f of b = 0.9: f = 1/2 (b 0.45) breaks, 3/4 (0.675) breaks,
  // 7/8 (0.7875) and 13/16 (0.73125) do not. The cheapest that breaks is b 0.45 (cost 50^2 + 10^2
  // against 62.5^2 + 10^2), and E_b does not move.
  ASSERT_EQ(s.report.at("points").size(), 4u);
  const std::vector<bool> breaks{true, true, false, false};
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(s.report.at("points")[i].at("breaks").get<bool>(), breaks[i]) << i;
  const std::vector<double> u = o.space().Normalised(s.start);
  EXPECT_NEAR(u[0], 0.5, 1e-12);
  EXPECT_NEAR(u[1], 0.45, 1e-12);
  EXPECT_NEAR(s.report.at("points")[0].at("cost").get<double>(), 2600.0, 1e-6);
  EXPECT_EQ(o.asked(), 5u);  // the start and the four points: the budget holds

  FitOptions from = ceres;
  from.start = s.start;
  const FitResult r = Fit(o, from);
  const std::vector<double> ur = o.space().Normalised(r.values);
  EXPECT_NEAR(ur[0], 0.7, 0.02);
  EXPECT_NEAR(ur[1], 0.65, 0.02);
}

TEST(PlateauStart, TheStartIsKeptOffThePlateauWithoutBudgetOrWhenNothingBreaks) {
  const auto kept = [](PlateauObjective& o, std::vector<double> u, std::size_t budget, std::size_t asked) {
    FitOptions f = Options();
    f.start = o.space().Values(u);
    const PlateauStart s = StartOffThePlateau(o, f, budget, [&o](const Evaluation& e) { return o.Trapped(e); });
    EXPECT_EQ(s.start, f.start);
    EXPECT_EQ(o.asked(), asked);
    return s.report;
  };
  PlateauObjective off;
  EXPECT_TRUE(kept(off, {0.6, 0.6}, 4, 1).is_null());  // only the start evaluated
  PlateauObjective no_budget;
  EXPECT_TRUE(kept(no_budget, {0.5, 0.9}, 0, 0).is_null());
  PlateauObjective everywhere(-1.0);
  const nlohmann::json report = kept(everywhere, {0.5, 0.9}, 3, 4);
  ASSERT_FALSE(report.is_null());
  EXPECT_FALSE(report.at("moved").get<bool>());
}

}  // namespace
}  // namespace agglofit::testing
