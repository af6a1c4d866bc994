// The scenario configuration: defaults from the paper and SPEC.md, errors that name the JSON path.
#include <cmath>
#include <filesystem>
#include <functional>
#include <fstream>

#include "agglofit/protocol/scenario.h"
#include "agglofit/protocol/scenario_file.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::protocol;

TEST(Scenario, DefaultsAreThePapersPlainStarchAt153MPa) {
  const Scenario s = ParseScenario(nlohmann::json::object());
  EXPECT_EQ(s.compaction.sigma_z, 153e6);
  EXPECT_EQ(s.compaction.piston_speed, 1e-3);  // Sec. 3
  EXPECT_EQ(s.engine.model.bond.E_b, 220e6);   // Sec. 4.2.2, constant fit
  EXPECT_EQ(s.engine.model.bond.sigma_c, 12e6);
  EXPECT_EQ(s.engine.model.bond.tau_c, 12e6);
  EXPECT_EQ(s.unloading.piston_speed, s.compaction.piston_speed);  // "with the same velocity"
}

TEST(Scenario, DieDiameterScalesWithTheCubeRootOfTheParticleCount) {
  // SPEC "Particles": 2.5 mm for 120,000 particles; D ~ N^(1/3).
  ExpectRelNear(2.5e-3, ParseScenario({{"sample", {{"particles", 120000}}}}).sample.die_diameter, 1e-15, "paper die");
  ExpectRelNear(1.25e-3, ParseScenario({{"sample", {{"particles", 15000}}}}).sample.die_diameter, 1e-12, "N / 8");
  EXPECT_EQ(ParseScenario({{"sample", {{"die_diameter_m", 1e-3}}}}).sample.die_diameter, 1e-3);
}

TEST(Scenario, ResolvedConfigurationHoldsEveryDefaultAndParsesBackToTheSame) {
  const Scenario s = ParseScenario({{"compaction", {{"sigma_z_Pa", 76e6}}}});
  EXPECT_EQ(s.resolved["compaction"]["sigma_z_Pa"], 76e6);
  EXPECT_EQ(s.resolved["diametral"]["stop_fraction_of_peak"], 0.3);
  EXPECT_EQ(s.resolved["engine"]["contact"]["k1_N_m"], 3e4);  // Table 1
  EXPECT_EQ(s.resolved["engine"]["bond"]["radius_rule"], "mean_overlap");
  EXPECT_EQ(ParseScenario(s.resolved).resolved, s.resolved);
}

TEST(Scenario, ErrorsNameThePathTheValueAndTheExpectation) {
  auto message = [](const nlohmann::json& j) {
    try {
      ParseScenario(j);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({{"compaction", {{"sigma_z_Pa", -1}}}}).find("$.compaction.sigma_z_Pa: got -1 Pa"), std::string::npos);
  EXPECT_NE(message({{"diametral", {{"platen_sped_m_s", 1e-3}}}}).find("$.diametral.platen_sped_m_s: unknown key"),
            std::string::npos);
  EXPECT_NE(message({{"compaction", {{"sigma_z_Pa", 1e6}, {"approach_until_sigma_z_Pa", 2e6}}}})
                .find("approach_until_sigma_z_Pa"), std::string::npos);
  EXPECT_NE(message({{"engine", {{"bond", {{"E_b_Pa", "soft"}}}}}}).find("$.engine.bond.E_b_Pa"), std::string::npos);
}

// `depth` arrays, one inside the other, around a 1.
std::string NestedArrays(std::size_t depth) { return std::string(depth, '[') + "1" + std::string(depth, ']'); }

std::string ConfigErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

// 100,000 levels (a 200 kB file) overflowed the stack in the copies and dumps that recurse over
// them; the parse now stops at kMaxJsonDepth, naming the file and the limit.
TEST(ScenarioFile, ADocumentNestedTooDeepIsRefusedNamingTheFileAndTheLimit) {
  const std::string file = ScratchPath("deep_scenario.json");
  std::ofstream(file) << "{\"sample\": {\"particles\": " << NestedArrays(100000) << "}}";
  const std::string error = ConfigErrorOf([&] { LoadScenario(file, {}); });
  std::filesystem::remove(file);
  EXPECT_NE(std::string::npos, error.find(file)) << error;
  EXPECT_NE(std::string::npos, error.find("nested deeper than " + std::to_string(kMaxJsonDepth) + " levels")) << error;
}

TEST(ScenarioFile, NestingUpToTheLimitParses) {
  // The document's own object is one level: kMaxJsonDepth levels in all are read, one more is not.
  EXPECT_NO_THROW(ParseJson("{\"a\": " + NestedArrays(kMaxJsonDepth - 1) + "}", "limit"));
  const std::string error = ConfigErrorOf([] { ParseJson("{\"a\": " + NestedArrays(kMaxJsonDepth) + "}", "one more"); });
  EXPECT_EQ(0u, error.find("one more: ")) << error;
}

TEST(Scenario, AnOverrideNestedTooDeepIsRefused) {
  nlohmann::json j = nlohmann::json::object();
  const std::string value = ConfigErrorOf([&] { ApplyOverride(j, "sample.particles=" + NestedArrays(100000)); });
  EXPECT_NE(std::string::npos, value.find("--set sample.particles: arrays and objects nested deeper than")) << value;
  std::string path = "a";
  for (int k = 0; k < 100000; ++k) path += ".a";
  const std::string deep = ConfigErrorOf([&] { ApplyOverride(j, path + "=1"); });
  EXPECT_NE(std::string::npos, deep.find("a path deeper than " + std::to_string(kMaxJsonDepth))) << deep.substr(0, 300);
}

// A value quoted in an error is cut to about 200 characters: a 100,000-character string or a long
// array gives a message of a few hundred characters that still says how long the value was.
TEST(Scenario, LongValuesAreCutInErrorMessages) {
  const std::string text(100000, 'x');
  const std::string s = ConfigErrorOf([&] { ParseScenario({{"diametral", {{"platen_speed_m_s", text}}}}); });
  EXPECT_NE(std::string::npos, s.find("$.diametral.platen_speed_m_s: got \"xxx")) << s.substr(0, 300);
  EXPECT_NE(std::string::npos, s.find("100000 characters")) << s.substr(0, 300);
  EXPECT_LT(s.size(), 600u);
  const std::string a = ConfigErrorOf([] { ParseScenario({{"sample", {{"junk", std::vector<int>(30000, 7)}}}}); });
  EXPECT_NE(std::string::npos, a.find("$.sample.junk: unknown key (value [7,7,")) << a.substr(0, 300);
  EXPECT_LT(a.size(), 900u);  // the list of the known keys follows the value
}

TEST(Scenario, OverridesSetNestedValuesFromTheCommandLine) {
  nlohmann::json j = nlohmann::json::object();
  ApplyOverride(j, "engine.bond.E_b_Pa=400e6");
  ApplyOverride(j, "engine.bond.radius_rule=fixed");
  EXPECT_EQ(j["engine"]["bond"]["E_b_Pa"], 400e6);
  EXPECT_EQ(j["engine"]["bond"]["radius_rule"], "fixed");
  EXPECT_THROW(ApplyOverride(j, "no_value"), ConfigError);
  EXPECT_THROW(ApplyOverride(j, "engine..bond=1"), ConfigError);
  EXPECT_THROW(ApplyOverride(j, "engine.bond.E_b_Pa.x=1"), ConfigError);  // inside a number
}

}  // namespace
}  // namespace agglofit::testing
