// The evaluation farm over MPI (calibration/farm.h): a small fit run without mpirun and with
// `mpirun -n 2` and `-n 4` writes the same bytes into every output file, apart from the fields that
// are timings or the rank count: "wall_seconds" and "ranks" of fit.json, "seconds" of each line of
// evaluations.jsonl, and the stages' "wall_seconds" in the metadata of a tablet's checkpoint.
// Three tablets, so that neither 2 nor 4 ranks divide the runs of an evaluation, and 4 ranks leave one
// idle. The fit's fourth point (sigma_c at the bottom of the box) does not seat tablet 1: the fit goes
// on with it infeasible, and the report names the tablet, the parameters and the rank. The table's
// sweep likewise on three ranks, and a two-case gap-check on two (a case per rank) and its rerun.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include <unistd.h>

#include "agglofit/engine/checkpoint.h"
#include "fixtures/shared_tablets.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

namespace fs = std::filesystem;

// More ranks than cores, as root (CI), and without the shared-memory single copy that a container
// without ptrace rights refuses.
const std::string kMpiexec =
    std::string(AGGLOFIT_MPIEXEC) + " --oversubscribe --allow-run-as-root --mca btl_vader_single_copy_mechanism none";

std::string Scratch() { return ::testing::TempDir() + "agglofit_farm_" + std::to_string(getpid()); }

// Every file below `root`, relative to it.
std::set<std::string> Files(const std::string& root) {
  std::set<std::string> out;
  for (const auto& f : fs::recursive_directory_iterator(root))
    if (f.is_regular_file()) out.insert(fs::relative(f.path(), root).string());
  return out;
}

std::string Bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

nlohmann::json WithoutTimings(nlohmann::json j) {
  j.erase("wall_seconds");
  j.erase("ranks");
  return j;
}

std::string LogWithoutTimings(const std::string& path) {
  std::istringstream in(Bytes(path));
  std::string line, out;
  while (std::getline(in, line)) {
    nlohmann::json j = nlohmann::json::parse(line);
    j.erase("seconds");
    out += j.dump() + "\n";
  }
  return out;
}

// A tablet checkpoint: its state re-saved without metadata (bytes), and its metadata without the
// stages' wall times.
std::pair<std::string, nlohmann::json> Checkpoint(const std::string& path, const std::string& scratch) {
  const engine::LoadedCheckpoint c = engine::LoadCheckpoint(path);
  engine::SaveCheckpoint(scratch, c.state);
  nlohmann::json meta = nlohmann::json::parse(c.metadata);
  for (auto& s : meta["record"]["stages"]) s.erase("wall_seconds");
  return {Bytes(scratch), meta};
}

struct FitRun {
  std::string out, cache, log;
};

// The fit of the three lab curves on three fresh tablets, on `ranks` ranks (0: without mpirun). NLopt,
// whose first sweep reaches a point where a tablet's run fails: the farm must report it and go on.
FitRun Fit(const std::string& dir, const std::string& scenario, int ranks) {
  const std::string name = ranks ? "n" + std::to_string(ranks) : "serial";
  FitRun r{dir + "/" + name + "/fit", dir + "/" + name + "/tablets", dir + "/" + name + ".log"};
  fs::create_directories(dir + "/" + name);
  std::string cmd = kBinary + " fit " + scenario + " --curves " + dir + "/lab/replicate_1.csv " + dir +
                    "/lab/replicate_2.csv " + dir + "/lab/replicate_3.csv --out " + r.out + " --cache " + r.cache +
                    " --max-evaluations 4 --method nlopt";
  if (ranks) cmd = kMpiexec + " -n " + std::to_string(ranks) + " " + cmd;
  EXPECT_EQ(std::system((cmd + " >" + r.log + ".out 2>" + r.log).c_str()), 0) << cmd << "\n" << ReadTextFile(r.log);
  return r;
}

TEST(MpiFarm, AFitWritesTheSameBytesOnOneTwoAndFourRanks) {
  const std::string dir = Scratch();
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string scenario = dir + "/small.json";
  std::ofstream(scenario) << shared::LooseScenario().dump();
  fs::copy(shared::LooseCache(), dir + "/lab_tablets", fs::copy_options::recursive);
  ASSERT_EQ(std::system((kBinary + " synth --Eb 220 --sigma-c 12 --replicates 3 --out " + dir + "/lab --cache " + dir +
                         "/lab_tablets --config " + scenario + " 2>" + dir + "/synth.log").c_str()),
            0)
      << ReadTextFile(dir + "/synth.log");

  const FitRun serial = Fit(dir, scenario, 0), two = Fit(dir, scenario, 2), four = Fit(dir, scenario, 4);
  ASSERT_FALSE(HasFailure());

  const std::set<std::string> outputs = Files(serial.out);
  for (const char* f : {"evaluations.jsonl", "fit.json", "fit_curve.csv", "fit.gp", "fit.png", "complete.json"})
    EXPECT_TRUE(outputs.count(f)) << f << " is missing (gnuplot draws fit.png; scripts/deps.sh installs it)";
  const nlohmann::json fit0 = nlohmann::json::parse(Bytes(serial.out + "/fit.json"));
  EXPECT_EQ(fit0.at("ranks"), 1);
  EXPECT_GE(fit0.at("infeasible").get<int>(), 1) << "the fit should meet the infeasible point and go on";
  for (const FitRun* r : {&two, &four}) {
    SCOPED_TRACE(r->out);
    EXPECT_EQ(Files(r->out), outputs) << "rank 0 writes the outputs, and no other rank writes beside it";
    const nlohmann::json fit = nlohmann::json::parse(Bytes(r->out + "/fit.json"));
    EXPECT_EQ(fit.at("ranks"), r == &two ? 2 : 4);
    EXPECT_EQ(WithoutTimings(fit).dump(2), WithoutTimings(fit0).dump(2));
    EXPECT_EQ(LogWithoutTimings(r->out + "/evaluations.jsonl"), LogWithoutTimings(serial.out + "/evaluations.jsonl"));
    for (const std::string f : {"fit_curve.csv", "fit.gp", "fit.png"})
      EXPECT_TRUE(Bytes(r->out + "/" + f) == Bytes(serial.out + "/" + f)) << f << " differs";
    // The tablets another rank prepared reach rank 0's cache: the same tablets as the serial run's.
    const std::set<std::string> cached = Files(r->cache);
    for (const std::string& f : Files(serial.cache)) {
      if (f.find("4_relaxation.ckpt") == std::string::npos) continue;
      ASSERT_TRUE(cached.count(f)) << f << " is not in " << r->cache;
      const auto a = Checkpoint(serial.cache + "/" + f, dir + "/a.ckpt"), b = Checkpoint(r->cache + "/" + f, dir + "/b.ckpt");
      EXPECT_TRUE(a.first == b.first) << f << ": another state";
      EXPECT_EQ(a.second, b.second) << f;
    }
  }

  // The infeasible point is reported with the tablet and the parameters (in the log too), and over
  // several ranks with the rank that ran it: tablet t of an evaluation of one point runs on rank
  // (t - 1) mod K.
  const std::regex failed(R"(evaluation +\d+: E_b [0-9.]+ MPa, sigma_c [0-9.]+ MPa -> infeasible \(the run failed on rank (\d)\): tablet (\d) of 3 \(packing seed \d\): )");
  for (const FitRun* r : {&two, &four}) {
    const std::string log = ReadTextFile(r->log);
    std::smatch m;
    ASSERT_TRUE(std::regex_search(log, m, failed)) << log;
    const int K = r == &two ? 2 : 4;
    EXPECT_EQ(std::stoi(m[1]), (std::stoi(m[2]) - 1) % K) << m[0];
  }
  EXPECT_NE(LogWithoutTimings(serial.out + "/evaluations.jsonl").find("\"failure\":\"tablet 1 of 3 (packing seed 1): "),
            std::string::npos);
  // Four ranks for three tablets: one idle, and the job says so; two ranks are all busy.
  EXPECT_NE(ReadTextFile(four.log).find("3 tablet runs of an evaluation on 4 ranks: rank(s) 3 idle"), std::string::npos)
      << ReadTextFile(four.log);
  EXPECT_EQ(ReadTextFile(two.log).find("idle"), std::string::npos) << ReadTextFile(two.log);
  fs::remove_all(dir);
}

// The table's sweep (the paper's six variants and a 2 x 2 grid: ten runs, which three ranks do not
// divide) on three ranks gives the table of the serial run. Timings stripped: "wall_seconds" of
// table.json, and the seconds at the end of table.md's footnote.
TEST(MpiFarm, TheTablesSweepOnThreeRanksGivesTheSerialTable) {
  const std::string dir = Scratch() + "_table";
  fs::remove_all(dir);
  fs::create_directories(dir);
  fs::copy(shared::LooseCache(), dir + "/tablets", fs::copy_options::recursive);
  const std::string config = dir + "/table.json";
  std::ofstream(config) << nlohmann::json{{"scenario", shared::LooseScenario()},
                                          {"facts", std::string(AGGLOFIT_SOURCE_DIR) + "/data/paper_facts.json"},
                                          {"grid", {{"E_b_MPa", {100, 400}}, {"sigma_c_MPa", {5, 20}}}}}
                               .dump();
  for (const std::string ranks : {"", "3"}) {
    std::string cmd = kBinary + " table " + config + " --out " + dir + "/out" + ranks + " --cache " + dir + "/tablets";
    if (!ranks.empty()) cmd = kMpiexec + " -n " + ranks + " " + cmd;
    ASSERT_EQ(std::system((cmd + " >/dev/null 2>" + dir + "/table" + ranks + ".log").c_str()), 0)
        << cmd << "\n" << ReadTextFile(dir + "/table" + ranks + ".log");
  }
  for (const std::string f : {"table.csv", "grid.csv"})
    EXPECT_TRUE(Bytes(dir + "/out/" + f) == Bytes(dir + "/out3/" + f)) << f << " differs";
  const nlohmann::json serial = nlohmann::json::parse(Bytes(dir + "/out/table.json")),
                       three = nlohmann::json::parse(Bytes(dir + "/out3/table.json"));
  EXPECT_EQ(serial.at("runs"), 10);
  EXPECT_EQ(serial.at("ranks"), 1);
  EXPECT_EQ(three.at("ranks"), 3);
  EXPECT_EQ(WithoutTimings(serial).dump(), WithoutTimings(three).dump());
  const std::regex seconds(R"(in \d+ s\.)");
  EXPECT_EQ(std::regex_replace(Bytes(dir + "/out/table.md"), seconds, "in - s."),
            std::regex_replace(Bytes(dir + "/out3/table.md"), seconds, "in - s."));
  fs::remove_all(dir);
}

// Without a key named "ranks", "seconds" or "wall_seconds" at any depth.
nlohmann::json WithoutTimingsDeep(nlohmann::json j) {
  if (j.is_object()) {
    for (const char* k : {"ranks", "seconds", "wall_seconds"}) j.erase(k);
    for (auto& [key, value] : j.items()) value = WithoutTimingsDeep(value);
  } else if (j.is_array()) {
    for (auto& value : j) value = WithoutTimingsDeep(value);
  }
  return j;
}

// Every file below `a` is below `b` too with the same content, apart from "ranks", "seconds" and
// "wall_seconds" in the JSON files and evaluations.jsonl, gap_check.md, whose table has a seconds
// column, the folder's lock file and gnuplot's error logs (a plot it could not draw, the toy curves:
// the log's text differs from run to run); and `b` holds no other file.
void ExpectSameGapCheckFiles(const std::string& a, const std::string& b) {
  SCOPED_TRACE(a + " against " + b);
  const std::set<std::string> files = Files(a);
  EXPECT_EQ(Files(b), files) << "rank 0 writes every output, and no other rank writes beside it";
  for (const std::string& f : files) {
    if (f == "gap_check.md" || f.find(".lock") != std::string::npos || f.find(".gnuplot.log") != std::string::npos) continue;
    const std::string x = Bytes(a + "/" + f), y = Bytes(b + "/" + f);
    if (f.size() > 5 && f.substr(f.size() - 5) == ".json")
      EXPECT_EQ(WithoutTimingsDeep(nlohmann::json::parse(x)).dump(1), WithoutTimingsDeep(nlohmann::json::parse(y)).dump(1)) << f;
    else if (f.find("evaluations.jsonl") != std::string::npos)
      EXPECT_EQ(LogWithoutTimings(a + "/" + f), LogWithoutTimings(b + "/" + f)) << f;
    else
      EXPECT_TRUE(x == y) << f << " differs";
  }
}

// A two-case gap-check (machine compliance withheld, and no effect: two lab replicates each, a
// 3-evaluation base fit and the screening of machine compliance and of pressure-dependent strength,
// whose probe does not seat the small tablet) without mpirun and on two ranks, one case per rank
// (case k of the name order on rank k). Every file of the serial run comes out the same
// (ExpectSameGapCheckFiles), and rank 1's lab packings reach rank 0's tablet cache. The infeasible
// screening point is reported with the rank that ran it, the tablet and the parameters, and the
// diagnosis goes on. Then a kill is mimicked (rank 1's case never reached rank 0): the rerun scores
// the finished case again without a run, and makes and diagnoses the other with its runs spread over
// both ranks (one case is fewer than two ranks; rank 1 stays idle and the job says so), to the same
// files again. Each run works in a folder of its own, so that the paths written into the outputs
// agree. (Three ranks, where both cases are fewer than the ranks, give the same files too; README,
// "Running over MPI".)
TEST(MpiFarm, GapCheckCasesGoRoundTheRanksAndGiveTheSerialFiles) {
  const std::string dir = Scratch() + "_gap";
  fs::remove_all(dir);
  const std::string scenario = dir + "/small.json";
  const std::string args = " gap-check " + scenario + " --out gc --cache tablets --case-effects machine_compliance "
                           "--strengths 1 --null-cases 1 --replicates 2 --base-evaluations 3 --refit-candidates 0 "
                           "--effects machine_compliance,pressure_dependent_strength --grid-points 20";
  auto run = [&](const std::string& name, int ranks) {
    const std::string cmd = "cd " + dir + "/" + name + " && " + (ranks ? kMpiexec + " -n " + std::to_string(ranks) + " " : "") +
                            kBinary + args;
    EXPECT_EQ(std::system((cmd + " >/dev/null 2>../" + name + ".log").c_str()), 0) << cmd << "\n" << ReadTextFile(dir + "/" + name + ".log");
    return ReadTextFile(dir + "/" + name + ".log");
  };
  fs::create_directories(dir + "/serial");
  fs::create_directories(dir + "/n2");
  std::ofstream(scenario) << shared::LooseScenario().dump();
  const std::string serial = run("serial", 0), two = run("n2", 2);
  ASSERT_FALSE(HasFailure());

  const std::set<std::string> files = Files(dir + "/serial/gc");
  for (const char* f : {"machine_compliance_1/gap.json", "none_1/gap.json", "cases/none_1/truth.json", "gap_check.json"})
    EXPECT_TRUE(files.count(f)) << f;
  ExpectSameGapCheckFiles(dir + "/serial/gc", dir + "/n2/gc");
  EXPECT_EQ(nlohmann::json::parse(Bytes(dir + "/n2/gc/gap_check.json")).at("ranks"), 2);
  EXPECT_NE(two.find("2 cases to diagnose on 2 ranks: one case per rank, in 1 round(s) of 2"), std::string::npos) << two;
  EXPECT_EQ(two.find("idle"), std::string::npos) << two;
  // The tablets rank 1 prepared in its scratch (none_1's lab packings) reach rank 0's cache.
  const std::set<std::string> cached = Files(dir + "/n2/tablets");
  std::size_t relaxed = 0;
  for (const std::string& f : Files(dir + "/serial/tablets")) {
    if (f.find("4_relaxation.ckpt") == std::string::npos) continue;
    ++relaxed;
    ASSERT_TRUE(cached.count(f)) << f << " is not in rank 0's cache";
    const auto a = Checkpoint(dir + "/serial/tablets/" + f, dir + "/a.ckpt"), b = Checkpoint(dir + "/n2/tablets/" + f, dir + "/b.ckpt");
    EXPECT_TRUE(a.first == b.first) << f << ": another state";
    EXPECT_EQ(a.second, b.second) << f;
  }
  EXPECT_GE(relaxed, 5u) << "two cases' lab packings and the diagnosis's tablet";

  // The screening's probe of pressure-dependent strength fails; it is weakened towards off (the
  // exponent halved, diagnosis.h) and the diagnosis goes on.
  for (const std::string c : {"machine_compliance_1", "none_1"}) {
    const nlohmann::json ranking = nlohmann::json::parse(Bytes(dir + "/serial/gc/" + c + "/gap.json")).at("ranking");
    double exponent = -1.0;
    for (const nlohmann::json& r : ranking)
      if (r.at("effect").get<std::string>() == "pressure_dependent_strength")
        for (const nlohmann::json& p : r.at("probe"))
          if (p.at("name").get<std::string>() == "pressure_dependent_strength.exponent") exponent = p.at("value").get<double>();
    EXPECT_TRUE(exponent == 0.5 || exponent == 0.25) << c << ": the probe's exponent " << exponent << " in " << ranking.dump();
    EXPECT_NE(Bytes(dir + "/serial/gc/" + c + "/evaluations.jsonl").find("\"failure\":\"tablet 1 of 1 (packing seed 1): diametral: "),
              std::string::npos)
        << c;
  }
  // Reported with the rank it ran on (rank 1's lines reach the job's standard error through rank 0),
  // the tablet and the parameters; without mpirun, with no rank.
  const std::string params = R"(all: evaluation \d+: E_b [0-9.]+ MPa, sigma_c [0-9.]+ MPa, pressure_dependent_strength.exponent [0-9.]+ - -> infeasible)";
  auto failed_on = [](int rank) {
    return R"( \(the run failed on rank )" + std::to_string(rank) + R"(\): tablet 1 of 1 \(packing seed 1\): diametral: the platens did not seat)";
  };
  EXPECT_TRUE(std::regex_search(two, std::regex("gap-check: machine_compliance_1: " + params + failed_on(0)))) << two;
  EXPECT_TRUE(std::regex_search(two, std::regex("gap-check: rank 1: none_1: " + params + failed_on(1)))) << two;
  EXPECT_TRUE(std::regex_search(serial, std::regex("gap-check: none_1: " + params + R"(: tablet 1 of 1 \(packing seed 1\): )"))) << serial;

  // Killed before rank 0 filed rank 1's case: no none_1 outputs, no made none_1 case, no summary.
  const std::string log_before = Bytes(dir + "/n2/gc/machine_compliance_1/evaluations.jsonl");
  for (const char* f : {"none_1", "cases/none_1", "gap_check.json", "gap_check.md", "complete.json"}) fs::remove_all(dir + "/n2/gc/" + f);
  const std::string resumed = run("n2", 2);
  EXPECT_NE(resumed.find("1 case diagnosed before (their gap.json is there): scored again from their logs"), std::string::npos) << resumed;
  EXPECT_EQ(resumed.find("making case machine_compliance_1"), std::string::npos) << resumed;
  EXPECT_TRUE(Bytes(dir + "/n2/gc/machine_compliance_1/evaluations.jsonl") == log_before) << "the finished case ran again";
  EXPECT_NE(resumed.find("making case none_1"), std::string::npos) << resumed;
  EXPECT_NE(resumed.find("1 case to diagnose on 2 ranks: fewer cases than ranks"), std::string::npos) << resumed;
  EXPECT_NE(resumed.find("farm: 1 tablet runs of an evaluation on 2 ranks: rank(s) 1 idle"), std::string::npos) << resumed;
  EXPECT_TRUE(std::regex_search(resumed, std::regex("gap-check: none_1: " + params + failed_on(0)))) << resumed;
  ExpectSameGapCheckFiles(dir + "/serial/gc", dir + "/n2/gc");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace agglofit::testing
