#pragma once
// A command's output folder, published as one unit. Opening it
//   1. locks the folder for this process (FileLock on DIR/.agglofit.lock, held until the object
//      ends): a second process on the same folder is refused, naming the folder and the holder's pid;
//   2. removes the previous run's completion marker, DIR/complete.json;
//   3. removes the previous outputs that this run writes again: the files complete.json listed and
//      the command's own output names, except the resumable ones (an evaluation log, checkpoints).
// Files are then written whole (file_publish.h) and recorded; Complete() writes complete.json last,
// listing them. A folder without complete.json holds no finished run: a run that failed or was killed
// leaves only its own files (and the resumable ones), never the previous run's beside them.
#include <set>
#include <string>
#include <vector>

#include "agglofit/engine/file_lock.h"

namespace agglofit::engine {

class OutputFolder {
 public:
  struct Layout {
    std::string command;                 // e.g. "fit", in complete.json
    std::string version;                 // the program's version, in complete.json (may be empty)
    std::vector<std::string> outputs;    // names (relative to DIR) this command writes; "name/" a folder
    std::vector<std::string> resumable;  // kept across runs: a file name in any folder, or "folder/"
  };
  static constexpr const char* kMarker = "complete.json";
  static constexpr const char* kLockFile = ".agglofit.lock";

  OutputFolder(std::string dir, Layout layout);

  const std::string& dir() const { return dir_; }
  // DIR/name, with its folder created.
  std::string Path(const std::string& name) const;
  // Publishes text as DIR/name and records it.
  void Write(const std::string& name, const std::string& text);
  // Records a file (or "folder/") that another writer made in the folder (a plot, a checkpoint).
  void Record(const std::string& name);
  // Whether `name` was written or recorded (complete.json will list it if it is there).
  bool Recorded(const std::string& name) const { return written_.count(name) > 0; }
  // Writes complete.json: the command, the version and the recorded files.
  void Complete() const;

  bool Resumable(const std::string& name) const;

 private:
  void RemoveStaleOutputs();

  std::string dir_;
  Layout layout_;
  FileLock lock_;
  std::set<std::string> written_;
};

}  // namespace agglofit::engine
