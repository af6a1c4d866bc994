#pragma once
// An exclusive advisory lock on a file (flock(2)), released when the holder ends or dies: a killed
// process never leaves a stale lock. The holder writes its pid into the file, so a refused second
// process can name it. The lock file is never removed (removing it would let two holders lock two
// different files of one name).
#include <string>

namespace agglofit::engine {

class FileLock {
 public:
  enum class Mode { kWait, kTry };
  // Creates the file if needed. kWait blocks until the lock is held; kTry returns at once, and
  // held() says whether it got it.
  FileLock(std::string path, Mode mode);
  ~FileLock();
  FileLock(FileLock&& other) noexcept;
  FileLock& operator=(FileLock&&) = delete;
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

  bool held() const { return held_; }
  const std::string& path() const { return path_; }
  // The pid the current holder wrote into the lock file; 0 when unknown (none yet written).
  static long HolderPid(const std::string& path);

 private:
  std::string path_;
  int fd_ = -1;
  bool held_ = false;
};

}  // namespace agglofit::engine
