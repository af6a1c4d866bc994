// The parameters of a fit, from names or scenario keys: where each value goes in the scenario.
#include <stdexcept>
#include <variant>

#include "agglofit/calibration/parameter_space.h"
#include "agglofit/protocol/scenario.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::calibration;
using namespace agglofit::protocol;

TEST(ParameterSpace, SigmaCCarriesTauCUnlessTauCIsFittedToo) {
  nlohmann::json j = nlohmann::json::object();
  const ParameterSpace tied = ParameterSpace::Make({"E_b", "sigma_c"});
  tied.Apply({300.0, 15.0}, j);
  const Scenario a = ParseScenario(j);
  EXPECT_EQ(300e6, a.engine.model.bond.E_b);
  EXPECT_EQ(15e6, a.engine.model.bond.sigma_c);
  EXPECT_EQ(15e6, a.engine.model.bond.tau_c);  // Sec. 4.1.3: sigma_c = tau_c

  nlohmann::json k = nlohmann::json::object();
  const ParameterSpace free = ParameterSpace::Make({"sigma_c", "tau_c"});
  free.Apply({15.0, 30.0}, k);
  const Scenario b = ParseScenario(k);
  EXPECT_EQ(15e6, b.engine.model.bond.sigma_c);
  EXPECT_EQ(30e6, b.engine.model.bond.tau_c);
  EXPECT_EQ(1u, free.Find("tau_c"));
  EXPECT_EQ(free.size(), free.Find("E_b"));
}

TEST(ParameterSpace, AnEffectParameterIsFittedByItsNameWithTheRegistrysBounds) {
  const ParameterSpace s = ParameterSpace::Make({"E_b", "bond_strength_spread.weibull_modulus"});
  const std::size_t m = s.Find("bond_strength_spread.weibull_modulus");
  ASSERT_EQ(1u, m);
  const EffectSpec* spec = FindEffect("bond_strength_spread");
  ASSERT_NE(nullptr, spec);
  EXPECT_EQ(spec->parameters[0].lo, s[m].lo);
  EXPECT_EQ(spec->parameters[0].hi, s[m].hi);
  nlohmann::json j = nlohmann::json::object();
  s.Apply({220.0, 7.5}, j);
  const Scenario sc = ParseScenario(j);
  ASSERT_EQ(1u, sc.effects.size()) << "setting the parameter switches the effect on";
  EXPECT_EQ(7.5, sc.effects[0].values.at("weibull_modulus"));
  EXPECT_EQ(1u, sc.engine.model.bond.hooks.size());
}

TEST(ParameterSpace, TextNamesEachValueWithItsUnitToFourDigits) {
  const ParameterSpace s = ParameterSpace::Default();
  EXPECT_EQ(s.Text({173.20508, 4.216965}), "E_b 173.2 MPa, sigma_c 4.217 MPa");
}

TEST(ParameterSpace, AnyScenarioKeyCanBeFittedWithItsBounds) {
  const ParameterSpace s = ParameterSpace::Make({"engine.contact.friction:0.2:0.8:lin"});
  ASSERT_EQ(1u, s.size());
  EXPECT_FALSE(s[0].log);
  EXPECT_EQ(0.5, s[0].FromUnit(0.5));  // linear: the middle of the bounds
  nlohmann::json j = nlohmann::json::object();
  s.Apply({0.35}, j);
  const Scenario sc = ParseScenario(j);
  EXPECT_EQ(0.35, std::get<engine::PaperContactLaw>(sc.engine.model.particle_contact).mu);
}

TEST(ParameterSpace, BondRadiusSwitchesTheRadiusRuleToFixed) {
  nlohmann::json j = nlohmann::json::object();
  ParameterSpace::Make({"bond_radius:2:10"}).Apply({6.0}, j);
  const Scenario sc = ParseScenario(j);
  EXPECT_EQ(engine::BondRadiusRule::kFixed, sc.engine.model.bond.radius_rule);
  EXPECT_EQ(6e-6, sc.engine.model.bond.fixed_radius);
}

TEST(ParameterSpace, MalformedItemsAreNamed) {
  for (const char* bad : {"Young", "E_b:1:2:cube", "engine.contact.friction", "E_b:5:1", "E_b:0:10:log", "E_b:x:10",
                          "E_b:1:2:3:4", "E_b,E_b"}) {
    std::vector<std::string> items{bad};
    if (std::string(bad) == "E_b,E_b") items = {"E_b", "E_b"};
    EXPECT_THROW(ParameterSpace::Make(items), std::invalid_argument) << bad;
  }
}

}  // namespace
}  // namespace agglofit::testing
