// The scenario configuration: defaults from the paper and SPEC.md, errors that name the JSON path.
#include <cmath>
#include <filesystem>
#include <functional>
#include <fstream>

#include <filesystem>

#include <sys/stat.h>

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

// A number beyond the double range (1e400) made nlohmann's parser throw out_of_range (406), which
// escaped the readers' errors (found by fuzz_checkpoint_reader in a checkpoint's metadata).
TEST(ScenarioFile, ANumberBeyondTheDoubleRangeIsAConfigErrorNamingTheFile) {
  const std::string error = ConfigErrorOf([] { ParseJson("{\"a\": 1e400}", "big.json"); });
  EXPECT_EQ(0u, error.find("big.json: ")) << error;
  EXPECT_NE(std::string::npos, error.find("1e400")) << error;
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
  ApplyOverride(j, "engine.bond.radius_rule=null");  // removes the key, so its alternative can be set
  EXPECT_FALSE(j["engine"]["bond"].contains("radius_rule"));
  EXPECT_EQ(j["engine"]["bond"]["E_b_Pa"], 400e6);
  EXPECT_THROW(ApplyOverride(j, "no_value"), ConfigError);
  EXPECT_THROW(ApplyOverride(j, "engine..bond=1"), ConfigError);
  EXPECT_THROW(ApplyOverride(j, "engine.bond.E_b_Pa.x=1"), ConfigError);  // inside a number
}

// The message of loading `text` as a scenario file (written to a scratch file named `name`), or "no error".
std::string LoadError(const std::string& name, const std::string& text) {
  const std::string path = ScratchPath(name);
  std::ofstream(path, std::ios::binary) << text;
  try {
    (void)LoadScenario(path, {});
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

TEST(ScenarioFile, NullOrEmptyObjectIsAnErrorNamingTheFile) {
  const std::string null = LoadError("null.json", "null\n");
  EXPECT_NE(null.find("null.json: $: the file holds null; expected a JSON object"), std::string::npos) << null;
  const std::string empty = LoadError("empty.json", "{}");
  EXPECT_NE(empty.find("empty.json: $: the file holds an empty object"), std::string::npos) << empty;
  const std::string nothing = LoadError("nothing.json", "");
  EXPECT_NE(nothing.find("nothing.json: not valid JSON"), std::string::npos) << nothing;
  EXPECT_EQ(LoadError("one.json", R"({"sample": {"seed": 2}})"), "no error");
}

TEST(ScenarioFile, ADuplicateKeyIsAnErrorNamingTheKeyAndTheFile) {
  const std::string top = LoadError("dup.json", R"({"sample": {"seed": 2}, "sample": {"seed": 3}})");
  EXPECT_NE(top.find("dup.json: $.sample: duplicate key"), std::string::npos) << top;
  const std::string nested = LoadError("dup2.json", R"({"engine": {"bond": {"E_b_Pa": 1e8, "E_b_Pa": 2e8}}})");
  EXPECT_NE(nested.find("dup2.json: $.engine.bond.E_b_Pa: duplicate key"), std::string::npos) << nested;
  // The same key in two different objects is no duplicate.
  EXPECT_EQ(LoadError("same.json", R"({"compaction": {"max_steps": 9}, "unloading": {"max_steps": 9}})"), "no error");
}

TEST(ScenarioFile, AUtf8ByteOrderMarkIsAcceptedAndUtf16IsNamed) {
  EXPECT_EQ(LoadError("bom.json", "\xEF\xBB\xBF{\"sample\": {\"seed\": 2}}"), "no error");
  const std::string utf16 = LoadError("utf16.json", std::string("\xFF\xFE{\0}\0", 6));
  EXPECT_NE(utf16.find("utf16.json: is UTF-16"), std::string::npos) << utf16;
}

TEST(ScenarioFile, NumberOverflowNamesTheFileAndThePath) {
  const std::string e = LoadError("big.json", R"({"compaction": {"sigma_z_Pa": 1e999}})");
  EXPECT_NE(e.find("big.json: $.compaction.sigma_z_Pa: "), std::string::npos) << e;
  EXPECT_NE(e.find("1e999"), std::string::npos) << e;
  const std::string in_array = LoadError("big2.json", R"({"effects": {"x": [1, 2, -1e400]}})");
  EXPECT_NE(in_array.find("big2.json: $.effects.x[2]: "), std::string::npos) << in_array;
}

TEST(ScenarioFile, SyntaxErrorsQuoteShortlyAndPrintably) {
  // A 1 MB string with a control byte in it: the parser's "last read" would be the whole string.
  const std::string e = LoadError("long.json", "{\"a\": \"" + std::string(1000000, 'x') + "\x01\"}");
  EXPECT_LT(e.size(), 1000u) << e.substr(0, 1000);
  EXPECT_NE(e.find("long.json: not valid JSON at $.a: "), std::string::npos) << e.substr(0, 1000);
}

TEST(ScenarioFile, OnlyARegularFileIsReadAndCannotOpenSaysWhy) {
  auto error = [](const std::string& path) {
    try {
      (void)LoadScenario(path, {});
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string missing = error(ScratchPath("missing.json"));
  EXPECT_NE(missing.find("missing.json: cannot open: No such file or directory"), std::string::npos) << missing;
  const std::string dir = ScratchPath("dir.json");
  std::filesystem::create_directories(dir);
  EXPECT_NE(error(dir).find("dir.json: is a directory; expected a regular file"), std::string::npos) << error(dir);
  const std::string fifo = ScratchPath("fifo.json");
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const std::string f = error(fifo);  // opening it would block for ever
  EXPECT_NE(f.find("fifo.json: is a FIFO (named pipe); expected a regular file"), std::string::npos) << f;
  std::filesystem::remove(fifo);
  std::filesystem::remove(dir);
}

TEST(Scenario, TheTimeStepHasAFloor) {
  // 1e-300 s would never move a wall: every stage would run to its step limit.
  const std::string e = LoadError("dt.json", R"({"engine": {"time_step_s": 1e-300}})");
  EXPECT_NE(e.find("dt.json: $.engine.time_step_s: got 1e-300 s; expected at least 1e-09 s"), std::string::npos) << e;
  EXPECT_EQ(LoadError("dt_ok.json", R"({"engine": {"time_step_s": 1e-9}})"), "no error");
  const std::string f = LoadError("factor.json", R"({"diametral": {"time_step_factor": 1e-10}})");
  EXPECT_NE(f.find("factor.json: $.diametral.time_step_factor: got 1e-10"), std::string::npos) << f;
}

// "auto" (the default) doubles the loading's step from kDoubleStepMinParticles tablet particles on,
// where the doubled step is stable;
// a number is taken as it is, and anything else is refused naming both forms.
TEST(Scenario, TheLoadingStepFactorIsAutoOrANumber) {
  const Scenario plain = ParseScenario(nlohmann::json::object());
  EXPECT_EQ(plain.resolved["diametral"]["time_step_factor"], "auto");
  EXPECT_EQ(LoadingStepFactor(plain.diametral, 300), 1.0);
  EXPECT_EQ(LoadingStepFactor(plain.diametral, kDoubleStepMinParticles - 1), 1.0);
  EXPECT_EQ(LoadingStepFactor(plain.diametral, kDoubleStepMinParticles), 2.0);
  EXPECT_EQ(LoadingStepFactor(plain.diametral, 120000), 2.0);
  // Where twice the step is unstable (stiff bonds), "auto" keeps the die stages' step; a number stays.
  EXPECT_EQ(LoadingStepFactor(plain.diametral, 120000, false), 1.0);
  const Scenario fixed = ParseScenario({{"diametral", {{"time_step_factor", 1.5}}}});
  EXPECT_EQ(LoadingStepFactor(fixed.diametral, 300), 1.5);
  EXPECT_EQ(LoadingStepFactor(fixed.diametral, 120000), 1.5);
  EXPECT_EQ(LoadingStepFactor(fixed.diametral, 120000, false), 1.5);
  EXPECT_EQ(fixed.resolved["diametral"]["time_step_factor"], 1.5);
  EXPECT_EQ(ParseScenario(plain.resolved).resolved, plain.resolved) << "the resolved \"auto\" parses back";
  const std::string e = LoadError("factor_word.json", R"({"diametral": {"time_step_factor": "fast"}})");
  EXPECT_NE(e.find(R"(factor_word.json: $.diametral.time_step_factor: got "fast"; expected "auto" or a number in (0, 100])"),
            std::string::npos)
      << e;
}

TEST(Scenario, TheParticleCountHasACeiling) {
  const std::string e = LoadError("n.json", R"({"sample": {"particles": 10000000}})");
  EXPECT_NE(e.find("n.json: $.sample.particles: got 10000000; expected at most 1000000"), std::string::npos) << e;
  EXPECT_EQ(LoadError("n_ok.json", R"({"sample": {"particles": 1000000}})"), "no error");
}

}  // namespace
}  // namespace agglofit::testing
