// A fit killed mid-run (SIGKILL, the harshest interruption) resumes from its evaluation log: the
// rerun reloads every finished evaluation, and no parameter point is simulated twice.
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "fixtures/shared_tablets.h"
#include "test_util.h"

extern char** environ;

namespace agglofit::testing {
namespace {



std::string Scratch() { return ::testing::TempDir() + "agglofit_resume_" + std::to_string(getpid()); }

std::size_t CompleteLines(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line))
    if (!line.empty() && nlohmann::json::accept(line)) ++n;
  return n;
}

TEST(FitResume, AKilledFitResumesFromItsLogWithoutRerunningAnEvaluation) {
  const std::string dir = Scratch();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string scenario = dir + "/small.json";
  std::ofstream(scenario) << shared::LooseScenario().dump();
  // The relaxed tablet of packing seed 1 that synth and fit use, from the fixture loose_tablets: a
  // copy, so that this test writes nothing into the shared folder.
  std::filesystem::copy(shared::LooseCache(), dir + "/tablets", std::filesystem::copy_options::recursive);
  const std::string common = " --cache " + dir + "/tablets --config " + scenario;
  ASSERT_EQ(std::system((kBinary + " synth --Eb 220 --sigma-c 12 --replicates 1 --out " + dir + "/lab" + common +
                         " 2>" + dir + "/synth.log").c_str()),
            0)
      << ReadTextFile(dir + "/synth.log");

  const std::string log = dir + "/fit/evaluations.jsonl";
  const std::vector<std::string> args{kBinary, "fit", scenario, "--curves", dir + "/lab/replicate_1.csv", "--out",
                                      dir + "/fit", "--cache", dir + "/tablets", "--max-evaluations", "5"};
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 2, (dir + "/first.log").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, kBinary.c_str(), &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  // Kill it once three evaluations are logged (or when it ends by itself, which fails below).
  int status = 0;
  while (CompleteLines(log) < 3 && waitpid(pid, &status, WNOHANG) == 0)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_EQ(kill(pid, SIGKILL), 0) << "the fit ended before it could be interrupted: " << ReadTextFile(dir + "/first.log");
  waitpid(pid, &status, 0);
  const std::size_t finished = CompleteLines(log);
  ASSERT_GE(finished, 3u);
  ASSERT_LT(finished, 5u) << "the kill came after the fit had finished";

  ASSERT_EQ(std::system((kBinary + " fit " + scenario + " --curves " + dir + "/lab/replicate_1.csv --out " + dir +
                         "/fit --cache " + dir + "/tablets --max-evaluations 5 >/dev/null 2>" + dir + "/second.log")
                            .c_str()),
            0)
      << ReadTextFile(dir + "/second.log");
  const std::string second = ReadTextFile(dir + "/second.log");
  EXPECT_NE(second.find("resuming: " + std::to_string(finished) + " evaluations reloaded"), std::string::npos) << second;
  // Every logged point is distinct: nothing finished before the kill was simulated again.
  std::ifstream in(log);
  std::string line;
  std::set<std::vector<double>> points;
  std::size_t complete = 0;
  while (std::getline(in, line)) {
    if (line.empty() || !nlohmann::json::accept(line)) continue;
    ++complete;
    points.insert(nlohmann::json::parse(line).at("values").get<std::vector<double>>());
  }
  EXPECT_EQ(points.size(), complete);
  const nlohmann::json fit = nlohmann::json::parse(ReadTextFile(dir + "/fit/fit.json"));
  EXPECT_EQ(fit.at("evaluations").get<std::size_t>(), points.size());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace agglofit::testing
