// The command line's outputs on a small loose tablet: progress written to a file carries no terminal
// escape codes, and a finished run is marked by complete.json listing its files; the tablet cache
// prepares an entry once when two preparers ask for it together.
#include <omp.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>
#include <unistd.h>

#include "agglofit/calibration/objective.h"
#include "fixtures/shared_tablets.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

namespace fs = std::filesystem;


struct Place {
  std::string dir, scenario, cache;
};

// A scratch folder with the loose scenario and an empty tablet cache.
Place MakePlace(const std::string& name) {
  Place p;
  p.dir = ScratchPath(name);
  fs::remove_all(p.dir);
  fs::create_directories(p.dir);
  p.scenario = p.dir + "/small.json";
  std::ofstream(p.scenario) << shared::LooseScenario().dump();
  p.cache = p.dir + "/tablets";
  return p;
}

int RunCommand(const std::string& args, const std::string& log) {
  return std::system((kBinary + " " + args + " >/dev/null 2>" + log).c_str());
}

nlohmann::json Marker(const std::string& dir) { return nlohmann::json::parse(ReadTextFile(dir + "/complete.json")); }

TEST(CommandOutputs, ProgressInALogFileHasNoTerminalEscapeCodes) {
  const Place p = MakePlace("progress");
  const std::string log = p.dir + "/synth.log";
  ASSERT_EQ(RunCommand("synth --Eb 220 --sigma-c 12 --replicates 1 --out " + p.dir + "/lab --cache " + p.cache + " --config " +
                    p.scenario,
                log),
            0)
      << ReadTextFile(log);
  const std::string text = ReadTextFile(log);
  // The tablet's preparation (status lines) and the replicate's line are there.
  EXPECT_NE(text.find("preparing tablet: "), std::string::npos) << text;
  EXPECT_NE(text.find("replicate_1.csv (packing seed 1)"), std::string::npos) << text;
  EXPECT_EQ(text.find('\x1b'), std::string::npos) << "an escape code in " << log << ":\n" << text;
  EXPECT_EQ(text.find('\r'), std::string::npos) << "a carriage return in " << log << ":\n" << text;
  const nlohmann::json m = Marker(p.dir + "/lab");
  EXPECT_EQ(m.at("command"), "synth");
  EXPECT_TRUE(m.contains("agglofit_version"));
  EXPECT_EQ(m.at("files"), nlohmann::json({"replicate_1.csv", "synth.json"}));
  fs::remove_all(p.dir);
}

TEST(TabletCache, TwoPreparersOfOneEntryPrepareItOnceAndTheSecondReusesIt) {
  const std::string cache = ScratchPath("cache_entry");
  fs::remove_all(cache);
  const nlohmann::json scenario = shared::LooseScenario();
  std::atomic<int> preparations[2] = {0, 0};
  calibration::Tablet tablets[2];
  std::string errors[2];
  auto prepare = [&](int k) {
    omp_set_num_threads(1);
    try {
      tablets[k] = calibration::PrepareTablet(scenario, 1, cache, [&, k](const protocol::ProgressInfo& i) {
        preparations[k] += i.quantity.rfind("preparing ", 0) == 0;
      });
    } catch (const std::exception& e) {
      errors[k] = e.what();
    }
  };
  std::thread a(prepare, 0), b(prepare, 1);
  a.join();
  b.join();
  ASSERT_EQ(errors[0], "");
  ASSERT_EQ(errors[1], "");
  // PrepareTablet says "preparing <entry>" before it runs the protocol: once in all.
  EXPECT_EQ(preparations[0] + preparations[1], 1) << preparations[0] << " and " << preparations[1] << " preparations";
  EXPECT_EQ(tablets[0].checkpoint, tablets[1].checkpoint);
  EXPECT_EQ(tablets[0].state.record.tablet_radius, tablets[1].state.record.tablet_radius);
  std::size_t leftovers = 0;
  for (const auto& e : fs::recursive_directory_iterator(cache))
    leftovers += e.path().string().find(".tmp") != std::string::npos;
  EXPECT_EQ(leftovers, 0u);
  fs::remove_all(cache);
}

}  // namespace
}  // namespace agglofit::testing
