#include "agglofit/engine/output_folder.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "agglofit/engine/file_publish.h"

namespace agglofit::engine {

namespace fs = std::filesystem;

namespace {

fs::path LockPath(const std::string& dir) {
  fs::create_directories(dir);
  return fs::path(dir) / OutputFolder::kLockFile;
}

// A name complete.json may list: relative and inside the folder (the file is not trusted further).
bool InsideFolder(const std::string& name) {
  const fs::path p(name);
  if (name.empty() || p.is_absolute()) return false;
  for (const fs::path& part : p)
    if (part == "..") return false;
  return true;
}

// The files the previous run's complete.json listed; none if it is missing or unreadable (it is
// replaced either way).
std::vector<std::string> PreviousOutputs(const fs::path& marker) {
  std::ifstream in(marker);
  if (!in) return {};
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  std::vector<std::string> names;
  if (!j.is_object() || !j.contains("files") || !j["files"].is_array()) return names;
  for (const nlohmann::json& f : j["files"])
    if (f.is_string()) names.push_back(f.get<std::string>());
  return names;
}

}  // namespace

OutputFolder::OutputFolder(std::string dir, Layout layout)
    : dir_(std::move(dir)), layout_(std::move(layout)), lock_(LockPath(dir_).string(), FileLock::Mode::kTry) {
  if (!lock_.held()) {
    const long pid = FileLock::HolderPid(lock_.path());
    throw std::runtime_error("output folder " + dir_ + " is in use by another agglofit process" +
                             (pid > 0 ? " (pid " + std::to_string(pid) + ")" : "") + " (lock " + lock_.path() +
                             "); wait for it to end or choose another --out");
  }
  const fs::path marker = fs::path(dir_) / kMarker;
  std::vector<std::string> previous = PreviousOutputs(marker);
  fs::remove(marker);  // first: from here on the folder holds no finished run
  previous.insert(previous.end(), layout_.outputs.begin(), layout_.outputs.end());
  for (const std::string& name : previous) {
    if (!InsideFolder(name) || Resumable(name)) continue;
    const fs::path p = fs::path(dir_) / name;
    if (name.back() == '/') fs::remove_all(p);
    else fs::remove(p);
  }
}

bool OutputFolder::Resumable(const std::string& name) const {
  for (const std::string& r : layout_.resumable) {
    if (r.empty()) continue;
    if (r.back() == '/' ? name.rfind(r, 0) == 0 : fs::path(name).filename() == r) return true;
  }
  return false;
}

std::string OutputFolder::Path(const std::string& name) const {
  const fs::path p = fs::path(dir_) / name;
  fs::create_directories(p.parent_path());
  return p.string();
}

void OutputFolder::Write(const std::string& name, const std::string& text) {
  PublishFile(Path(name), text);
  written_.insert(name);
}

void OutputFolder::Record(const std::string& name) { written_.insert(name); }

void OutputFolder::Complete() const {
  // Only what is there: a plot gnuplot did not make, a log the run did not start, are not listed.
  std::vector<std::string> files;
  for (const std::string& name : written_)
    if (fs::exists(fs::path(dir_) / name)) files.push_back(name);
  nlohmann::json j = {{"command", layout_.command}, {"files", files}};
  if (!layout_.version.empty()) j["agglofit_version"] = layout_.version;
  PublishFile((fs::path(dir_) / kMarker).string(), j.dump(2) + "\n");
}

}  // namespace agglofit::engine
