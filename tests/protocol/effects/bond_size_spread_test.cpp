// bond_size_spread (protocol/src/effects/bond_size_spread.cpp): the lognormal law of the area factors
// with unit mean, stiffness and strength per area untouched, a stream of its own, and a tablet's bonds.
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

std::shared_ptr<const engine::BondHooks> Hooks(const std::string& effect, const std::string& key, double value) {
  return FindEffect(effect)->make({{{key, value}}})->BondHooks();
}

engine::ParallelBondState PaperBond() {
  engine::ParallelBondState b;
  b.rb = 8e-6;
  b.kn_b = 5.5e12;
  b.kt_b = 2.2e12;
  b.sigma_c = 12e6;
  b.tau_c = 24e6;
  return b;
}

engine::BondSite Site(int k) { return {k, k + 1, 20e-6, 15e-6, 1e-6, engine::MixSeed(1, k, k + 1)}; }

// Over many bonds the area factor X = (rb / rb_rule)^2 has ln X ~ Normal(-s^2/2, s^2), s^2 = ln(1 + cv^2)
// (Kolmogorov-Smirnov distance below the 0.1 % critical value 1.95 / sqrt(n)), mean 1 and coefficient of
// variation cv; stiffness and strength per area stay as the radius rule left them.
TEST(BondSizeSpread, AreaFactorsAreLognormalWithUnitMeanAndTheGivenSpread) {
  for (double cv : {0.2, 0.5, 1.0}) {
    const auto hooks = Hooks("bond_size_spread", "area_cv", cv);
    ASSERT_NE(hooks, nullptr);
    const int n = 20000;
    std::vector<double> x(n);
    for (int k = 0; k < n; ++k) {
      engine::ParallelBondState b = PaperBond();
      hooks->OnCreate(Site(k), b);
      x[k] = (b.rb / 8e-6) * (b.rb / 8e-6);
      ASSERT_EQ(5.5e12, b.kn_b);
      ASSERT_EQ(2.2e12, b.kt_b);
      ASSERT_EQ(12e6, b.sigma_c);
      ASSERT_EQ(24e6, b.tau_c);
    }
    const double s = std::sqrt(std::log(1.0 + cv * cv));
    double mean = 0.0, var = 0.0;
    for (double v : x) mean += v / n;
    for (double v : x) var += (v - mean) * (v - mean) / (n - 1);
    EXPECT_NEAR(1.0, mean, 4.0 * cv / std::sqrt(n)) << "cv = " << cv;  // 4 standard errors
    // The sample cv of a lognormal is noisy (heavy tail): 10 % at cv = 1 is ~4 of its standard errors.
    ExpectRelNear(cv, std::sqrt(var) / mean, 0.1, "coefficient of variation at cv = " + std::to_string(cv));
    std::sort(x.begin(), x.end());
    double ks = 0.0;
    for (int k = 0; k < n; ++k) {
      const double cdf = 0.5 * std::erfc(-(std::log(x[k]) + 0.5 * s * s) / (s * std::sqrt(2.0)));
      ks = std::max({ks, std::abs(cdf - static_cast<double>(k) / n), std::abs(cdf - static_cast<double>(k + 1) / n)});
    }
    EXPECT_LT(ks, 1.95 / std::sqrt(n)) << "cv = " << cv;
  }
}

TEST(BondSizeSpread, ZeroSpreadKeepsTheRadiusRulesValueBitForBit) {
  const auto hooks = Hooks("bond_size_spread", "area_cv", 0.0);
  for (int k = 0; k < 1000; ++k) {
    engine::ParallelBondState b = PaperBond();
    hooks->OnCreate(Site(k), b);
    ASSERT_EQ(8e-6, b.rb);
  }
}

// Both spreads draw from the same bond seed, each from its own stream: their factors are uncorrelated
// (|r| below 4 / sqrt(n), four standard errors of a zero correlation).
TEST(BondSizeSpread, ItsDrawIsIndependentOfTheStrengthSpreadsFromTheSameSeed) {
  const auto size = Hooks("bond_size_spread", "area_cv", 0.5);
  const auto strength = Hooks("bond_strength_spread", "weibull_modulus", 5.0);
  const int n = 20000;
  std::vector<double> a(n), b(n);
  for (int k = 0; k < n; ++k) {
    engine::ParallelBondState s = PaperBond();
    size->OnCreate(Site(k), s);
    strength->OnCreate(Site(k), s);
    a[k] = std::log(s.rb / 8e-6);
    b[k] = std::log(s.sigma_c / 12e6);
  }
  double ma = 0.0, mb = 0.0;
  for (int k = 0; k < n; ++k) ma += a[k] / n, mb += b[k] / n;
  double sab = 0.0, saa = 0.0, sbb = 0.0;
  for (int k = 0; k < n; ++k) {
    sab += (a[k] - ma) * (b[k] - mb);
    saa += (a[k] - ma) * (a[k] - ma);
    sbb += (b[k] - mb) * (b[k] - mb);
  }
  EXPECT_LT(std::abs(sab / std::sqrt(saa * sbb)), 4.0 / std::sqrt(n));
}

// On the shared relaxed tablet: every bond keeps the radius rule's stiffness and strength per area, the
// areas spread around the rule's one with unit mean, reproducibly from the seed.
TEST(BondSizeSpread, BondsOfATabletSpreadAroundTheRadiusRulesAreaWithUnitMean) {
  auto bonds = [](const nlohmann::json& effects, std::uint64_t seed) {
    nlohmann::json j = shared::ProtocolScenario();
    if (!effects.is_null()) j["effects"] = effects;
    j["engine"]["bond"]["seed"] = seed;
    ProtocolCheckpoint t = ReadProtocolCheckpoint(CheckpointPath(shared::ProtocolRunDir(), Stage::kRelaxation));
    Simulation sim(ParseScenario(j).engine.model, std::move(t.state));
    sim.FormBonds();
    return sim.state().bonds.state;
  };
  const nlohmann::json spread = {{"bond_size_spread", {{"area_cv", 0.5}}}};
  const auto plain = bonds(nullptr, 1), a = bonds(spread, 1), again = bonds(spread, 1), other = bonds(spread, 2);
  ASSERT_GT(plain.size(), 100u);
  ASSERT_EQ(plain.size(), a.size());
  double mean = 0.0, var = 0.0;
  std::vector<double> x;
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(plain[k].kn_b, a[k].kn_b);
    EXPECT_EQ(plain[k].kt_b, a[k].kt_b);
    EXPECT_EQ(plain[k].sigma_c, a[k].sigma_c);
    EXPECT_EQ(plain[k].tau_c, a[k].tau_c);
    EXPECT_EQ(again[k].rb, a[k].rb);
    x.push_back(a[k].Area() / plain[k].Area());
  }
  for (double v : x) mean += v / x.size();
  for (double v : x) var += (v - mean) * (v - mean) / (x.size() - 1);
  EXPECT_NEAR(1.0, mean, 4.0 * 0.5 / std::sqrt(x.size()));
  ExpectRelNear(0.5, std::sqrt(var) / mean, 0.3, "spread of the tablet's bond areas (a few hundred bonds)");
  std::size_t same = 0;
  for (std::size_t k = 0; k < a.size(); ++k) same += other[k].rb == a[k].rb;
  EXPECT_LT(same, a.size() / 100) << "another seed draws other sizes";
}

}  // namespace
}  // namespace agglofit::testing
