// The commands' output folders (README "Output folders"): every command refuses a folder another
// process holds, at once and before any tablet is prepared, naming the folder and the holder's pid;
// a failed rerun leaves neither the marker nor the previous run's results, only the resumable log.
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <fstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include "agglofit/engine/output_folder.h"
#include "run_agglofit.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

std::string Curve(const std::string& name) {
  const std::string path = ScratchPath(name);
  std::ofstream c(path);
  c << "dLD,sigma1_MPa\n";
  for (int k = 1; k <= 40; ++k) c << 0.0005 * k << ',' << (k <= 20 ? 0.05 * k : 0.05 * (40 - k) + 0.1) << '\n';
  return path;
}

TEST(OutputLock, EveryCommandRefusesAFolderAnotherProcessHolds) {
  const std::string out = ScratchPath("held_out"), cache = ScratchPath("held_cache");
  std::filesystem::remove_all(out);
  const std::string curve = Curve("held_curve.csv");
  // This test process holds the folder as a running command would.
  const engine::OutputFolder held(out, {"test", "", {}, {}});
  const std::string places = " --out " + out + " --cache " + cache;
  const std::string facts = std::string(AGGLOFIT_SOURCE_DIR) + "/data/paper_facts.json";
  const std::string table = ScratchPath("held_table.json");
  std::ofstream(table) << "{\"facts\": \"" << facts << "\"}\n";
  for (const std::string& args :
       {"synth --Eb 220 --sigma-c 12" + places, "fit --curves " + curve + places,
        "characterise " + curve + " --facts " + facts + places, "table " + table + places, "gap --curves " + curve + places,
        "gap-check" + places, "simulate --quiet --out " + out}) {
    const CommandResult r = RunAgglofit(args);
    EXPECT_NE(r.status, 0) << args << ": " << r.output;
    EXPECT_NE(r.output.find(out), std::string::npos) << args << ": " << r.output;
    EXPECT_NE(r.output.find("pid " + std::to_string(getpid())), std::string::npos) << args << ": " << r.output;
  }
  EXPECT_FALSE(std::filesystem::exists(cache)) << "a tablet was prepared";
  EXPECT_FALSE(std::filesystem::exists(out + "/checkpoints")) << "simulate started";
}

// A folder as a finished fit left it: its results, its evaluation log and the marker listing them.
void FinishedFit(const std::string& out) {
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(out);
  for (const char* f : {"fit.json", "fit_curve.csv", "fit.gp", "fit.png"}) std::ofstream(out + "/" + f) << "previous\n";
  std::ofstream(out + "/evaluations.jsonl") << "{\"values\": [220, 12]}\n";
  std::ofstream(out + "/complete.json")
      << nlohmann::json{{"command", "fit"}, {"files", {"evaluations.jsonl", "fit.gp", "fit.json", "fit.png", "fit_curve.csv"}}};
}

TEST(OutputFolder, AFailedRerunLeavesNoMarkerAndNoStaleResultsButKeepsTheEvaluationLog) {
  const std::string curve = Curve("rerun_curve.csv");
  for (const std::string command : {"fit", "characterise"}) {
    const std::string out = ScratchPath("rerun_" + command);
    FinishedFit(out);
    const std::string log = ReadTextFile(out + "/evaluations.jsonl");
    // The rerun fails on its scenario, after it has taken the folder.
    const std::string args = command == "fit" ? "fit --curves " + curve
                                              : "characterise " + curve + " --facts " + AGGLOFIT_SOURCE_DIR + "/data/paper_facts.json";
    const CommandResult r = RunAgglofit(args + " --set sample.particles=-1 --out " + out + " --cache " + ScratchPath("rerun_cache"));
    ASSERT_NE(r.status, 0) << r.output;
    ASSERT_NE(r.output.find("sample.particles"), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(out + "/complete.json")) << command << ": the failed rerun's folder looks finished";
    for (const char* f : {"fit.json", "fit_curve.csv", "fit.gp", "fit.png"})
      EXPECT_FALSE(std::filesystem::exists(out + "/" + f)) << command << ": the previous " << f << " looks current";
    EXPECT_EQ(ReadTextFile(out + "/evaluations.jsonl"), log) << command << ": the resumable log was not kept";
  }
}

TEST(OutputFolder, AFailedSynthRerunRemovesThePreviousReplicates) {
  const std::string out = ScratchPath("rerun_synth");
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(out);
  for (const char* f : {"replicate_1.csv", "replicate_2.csv", "replicate_3.csv", "replicate_4.csv", "synth.json"})
    std::ofstream(out + "/" + f) << "previous\n";
  // A marker of a run of four replicates; the rerun asks for three.
  std::ofstream(out + "/complete.json")
      << nlohmann::json{{"command", "synth"},
                        {"files", {"replicate_1.csv", "replicate_2.csv", "replicate_3.csv", "replicate_4.csv", "synth.json"}}};
  const CommandResult r = RunAgglofit("synth --Eb 220 --sigma-c 12 --replicates 3 --set sample.particles=-1 --out " + out + " --cache " +
                         ScratchPath("rerun_cache"));
  ASSERT_NE(r.status, 0) << r.output;
  std::size_t left = 0;
  for (const auto& e : std::filesystem::directory_iterator(out)) left += e.path().filename() != ".agglofit.lock";
  EXPECT_EQ(left, 0u) << "files of the previous run are left";
}

}  // namespace
}  // namespace agglofit::testing
