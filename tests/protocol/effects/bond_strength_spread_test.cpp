// bond_strength_spread (protocol/src/effects/bond_strength_spread.cpp): the Weibull law of the factors,
// and a tablet's bonds drawing their strengths from the seed.
#include <algorithm>
#include <cmath>
#include <vector>

#include "agglofit/protocol/effects/effect.h"
#include "agglofit/protocol/protocol.h"
#include "fixtures/shared_tablets.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::protocol;

// The Weibull factor's distribution against its closed form, from the hook itself over many bonds:
// unit mean, coefficient of variation sqrt(G(1 + 2/m) / G(1 + 1/m)^2 - 1), and the CDF
// 1 - exp(-(x / lambda)^m) (Kolmogorov-Smirnov distance below the 0.1 % critical value 1.95 / sqrt(n)).
TEST(BondStrengthSpread, FactorsFollowTheWeibullLawWithUnitMean) {
  for (double m : {2.0, 5.0, 20.0}) {
    const EffectSpec* spec = FindEffect("bond_strength_spread");
    ASSERT_NE(spec, nullptr);
    const auto hooks = spec->make({{{"weibull_modulus", m}}})->BondHooks();
    ASSERT_NE(hooks, nullptr);
    const int n = 20000;
    std::vector<double> x(n);
    for (int k = 0; k < n; ++k) {
      engine::ParallelBondState b;
      b.sigma_c = 12e6;
      b.tau_c = 24e6;
      hooks->OnCreate({k, k + 1, 20e-6, 20e-6, 1e-6, engine::MixSeed(1, k, k + 1)}, b);
      x[k] = b.sigma_c / 12e6;
      ASSERT_DOUBLE_EQ(x[k], b.tau_c / 24e6) << "one factor for both strengths";
    }
    double mean = 0.0, var = 0.0;
    for (double v : x) mean += v / n;
    for (double v : x) var += (v - mean) * (v - mean) / (n - 1);
    const double g1 = std::tgamma(1.0 + 1.0 / m), g2 = std::tgamma(1.0 + 2.0 / m);
    const double cv = std::sqrt(g2 / (g1 * g1) - 1.0);
    EXPECT_NEAR(1.0, mean, 4.0 * cv / std::sqrt(n)) << "m = " << m;  // 4 standard errors
    ExpectRelNear(cv, std::sqrt(var) / mean, 0.05, "coefficient of variation at m = " + std::to_string(m));
    std::sort(x.begin(), x.end());
    double ks = 0.0;
    for (int k = 0; k < n; ++k) {
      const double cdf = 1.0 - std::exp(-std::pow(x[k] * g1, m));
      ks = std::max({ks, std::abs(cdf - static_cast<double>(k) / n), std::abs(cdf - static_cast<double>(k + 1) / n)});
    }
    EXPECT_LT(ks, 1.95 / std::sqrt(n)) << "m = " << m;
  }
}

// On the shared relaxed tablet: the bonds get their own strengths, reproducibly from the seed, with
// the spread of the law; another seed gives other strengths; the default bonds all have sigma_c.
TEST(BondStrengthSpread, BondsOfATabletDrawTheirStrengthsFromTheSeed) {
  auto strengths = [](const nlohmann::json& effects, std::uint64_t seed) {
    nlohmann::json j = shared::ProtocolScenario();
    if (!effects.is_null()) j["effects"] = effects;
    j["engine"]["bond"]["seed"] = seed;
    const Scenario s = ParseScenario(j);
    ProtocolCheckpoint t = ReadProtocolCheckpoint(CheckpointPath(shared::ProtocolRunDir(), Stage::kRelaxation));
    Simulation sim(s.engine.model, std::move(t.state));
    sim.FormBonds();
    std::vector<double> out;
    for (const engine::ParallelBondState& b : sim.state().bonds.state) out.push_back(b.sigma_c);
    return out;
  };
  const std::vector<double> plain = strengths(nullptr, 1);
  ASSERT_GT(plain.size(), 100u);
  for (double v : plain) ASSERT_EQ(12e6, v);
  const nlohmann::json spread = {{"bond_strength_spread", {{"weibull_modulus", 4}}}};
  const std::vector<double> a = strengths(spread, 1), b = strengths(spread, 1), c = strengths(spread, 2);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  double mean = 0.0, var = 0.0;
  for (double v : a) mean += v / a.size();
  for (double v : a) var += (v - mean) * (v - mean) / (a.size() - 1);
  const double g1 = std::tgamma(1.25), cv = std::sqrt(std::tgamma(1.5) / (g1 * g1) - 1.0);
  EXPECT_NEAR(12e6, mean, 12e6 * 4.0 * cv / std::sqrt(a.size()));
  ExpectRelNear(cv, std::sqrt(var) / mean, 0.25, "spread of the tablet's bond strengths (a few hundred bonds)");
}

}  // namespace
}  // namespace agglofit::testing
