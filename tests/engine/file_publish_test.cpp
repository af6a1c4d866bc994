// Files written whole under names of their own, the advisory lock, and the output folder published
// as one unit (engine/file_publish.h, file_lock.h, output_folder.h).
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include "agglofit/engine/file_lock.h"
#include "agglofit/engine/file_publish.h"
#include "agglofit/engine/output_folder.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

namespace fs = std::filesystem;

std::string FreshDir(const std::string& name) {
  const std::string dir = ScratchPath(name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A child process that runs `work`, tells the parent through a pipe that it is done, and waits for
// the parent's word before it exits (so whatever it holds is held meanwhile).
struct Child {
  pid_t pid = -1;
  int ready[2], release[2];
  template <class Work>
  explicit Child(Work&& work) {
    if (pipe(ready) != 0 || pipe(release) != 0) throw std::runtime_error("pipe");
    pid = fork();
    if (pid == 0) {
      std::string said;
      try {
        said = work();
      } catch (const std::exception& e) {
        said = std::string("error: ") + e.what();
      }
      said += '\n';
      (void)!write(ready[1], said.data(), said.size());
      char c;
      (void)!read(release[0], &c, 1);
      _exit(0);
    }
  }
  std::string Said() {
    std::string s;
    char c;
    while (read(ready[0], &c, 1) == 1 && c != '\n') s += c;
    return s;
  }
  void End() {
    (void)!write(release[1], "x", 1);
    int status;
    waitpid(pid, &status, 0);
  }
};

TEST(FilePublish, TemporaryNamesDifferBetweenCallsAndBetweenProcesses) {
  const std::string path = ScratchPath("unique/file.json");
  std::set<std::string> names;
  for (int k = 0; k < 1000; ++k) names.insert(UniqueTempPath(path));
  EXPECT_EQ(names.size(), 1000u);
  EXPECT_EQ(names.count(path + ".tmp"), 0u) << "the one fixed name two writers would share";
  Child child([&] { return UniqueTempPath(path); });
  const std::string theirs = child.Said();
  child.End();
  EXPECT_EQ(names.count(theirs), 0u) << theirs;
  EXPECT_NE(theirs.find(std::to_string(child.pid)), std::string::npos) << theirs;
}

TEST(FilePublish, TwoWritersOfOneFileLeaveOneWholeVersionAndNoTemporaryFile) {
  const std::string dir = FreshDir("publish_race");
  const std::string path = dir + "/out.csv";
  const std::string a(200000, 'a'), b(300000, 'b');
  auto writer = [&](const std::string& text, std::string* error) {
    try {
      for (int k = 0; k < 100; ++k) PublishFile(path, text);
    } catch (const std::exception& e) {
      *error = e.what();
    }
  };
  std::string error_a, error_b;
  std::thread ta(writer, std::cref(a), &error_a), tb(writer, std::cref(b), &error_b);
  ta.join();
  tb.join();
  EXPECT_EQ(error_a, "");
  EXPECT_EQ(error_b, "");
  const std::string got = Slurp(path);
  EXPECT_TRUE(got == a || got == b) << "a mixed file of " << got.size() << " bytes";
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1u) << "temporary files left behind";
}

TEST(FilePublish, AWriterThatThrowsLeavesTheOldFileAndNoTemporaryFile) {
  const std::string dir = FreshDir("publish_throw");
  const std::string path = dir + "/state.ckpt";
  PublishFile(path, std::string("old"));
  EXPECT_THROW(PublishFile(path,
                           [](std::ostream& out) {
                             out << "half of a new version";
                             throw std::logic_error("the writer failed");
                           }),
               std::logic_error);
  EXPECT_EQ("old", Slurp(path));
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  EXPECT_EQ(1u, files) << "a temporary file was left behind";
}

TEST(FileLock, ASecondHolderIsRefusedAndLearnsTheFirstOnesPid) {
  const std::string path = FreshDir("lock") + "/.lock";
  Child child([&] {
    static std::optional<FileLock> held;  // held until the child exits
    held.emplace(path, FileLock::Mode::kTry);
    return std::string(held->held() ? "held" : "refused");
  });
  ASSERT_EQ(child.Said(), "held");
  {
    const FileLock second(path, FileLock::Mode::kTry);
    EXPECT_FALSE(second.held());
    EXPECT_EQ(FileLock::HolderPid(path), child.pid);
  }
  child.End();
  // The child is gone, and its lock with it (no stale lock after a crash either: flock dies with the holder).
  const FileLock after(path, FileLock::Mode::kTry);
  EXPECT_TRUE(after.held());
  EXPECT_EQ(FileLock::HolderPid(path), getpid());
}

OutputFolder::Layout FitLayout() { return {"fit", "9.9.9", {"fit.json", "fit.png"}, {"evaluations.jsonl"}}; }

TEST(OutputFolder, ARerunUnmarksTheFolderAndRemovesStaleOutputsButKeepsTheLog) {
  const std::string dir = FreshDir("folder_rerun");
  {
    OutputFolder first(dir, FitLayout());
    first.Write("fit.json", "old fit\n");
    std::ofstream(first.Path("fit.png")) << "old picture";
    first.Record("fit.png");
    std::ofstream(first.Path("evaluations.jsonl")) << "{\"values\":[1]}\n";
    first.Record("evaluations.jsonl");
    first.Write("extra/notes.md", "listed only in complete.json\n");
    first.Complete();
  }
  const nlohmann::json marker = nlohmann::json::parse(Slurp(dir + "/complete.json"));
  EXPECT_EQ(marker.at("command"), "fit");
  EXPECT_EQ(marker.at("agglofit_version"), "9.9.9");
  EXPECT_EQ(marker.at("files"),
            nlohmann::json({"evaluations.jsonl", "extra/notes.md", "fit.json", "fit.png"}));
  {
    // The rerun fails after writing fit.json: the previous run's other outputs must not stay beside it.
    OutputFolder second(dir, FitLayout());
    EXPECT_FALSE(fs::exists(dir + "/complete.json"));
    EXPECT_FALSE(fs::exists(dir + "/fit.json"));
    second.Write("fit.json", "new fit\n");
  }
  EXPECT_FALSE(fs::exists(dir + "/complete.json"));
  EXPECT_EQ(Slurp(dir + "/fit.json"), "new fit\n");
  EXPECT_FALSE(fs::exists(dir + "/fit.png"));
  EXPECT_FALSE(fs::exists(dir + "/extra/notes.md"));
  EXPECT_EQ(Slurp(dir + "/evaluations.jsonl"), "{\"values\":[1]}\n");
}

TEST(OutputFolder, ANameInCompleteJsonOutsideTheFolderIsNotRemoved) {
  const std::string dir = FreshDir("folder_outside");
  const std::string outside = ScratchPath("folder_outside_victim.txt");
  std::ofstream(outside) << "keep";
  const std::string relative = "../" + fs::path(outside).filename().string();
  std::ofstream(dir + "/complete.json") << nlohmann::json{{"files", {relative, outside}}}.dump();
  { const OutputFolder folder(dir, FitLayout()); }
  EXPECT_TRUE(fs::exists(outside));
  fs::remove(outside);
}

TEST(OutputFolder, ASecondProcessOnTheFolderIsRefusedNamingItAndTheHolder) {
  const std::string dir = FreshDir("folder_busy");
  Child child([&] {
    static std::optional<OutputFolder> held;
    held.emplace(dir, FitLayout());
    return std::string("open");
  });
  ASSERT_EQ(child.Said(), "open");
  try {
    OutputFolder second(dir, FitLayout());
    ADD_FAILURE() << "a second holder of " << dir << " was let in";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(dir), std::string::npos) << what;
    EXPECT_NE(what.find("pid " + std::to_string(child.pid)), std::string::npos) << what;
  }
  child.End();
}

}  // namespace
}  // namespace agglofit::testing
