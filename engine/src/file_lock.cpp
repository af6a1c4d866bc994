#include "agglofit/engine/file_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <utility>

namespace agglofit::engine {

FileLock::FileLock(std::string path, Mode mode) : path_(std::move(path)) {
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error(path_ + ": cannot open the lock file: " + std::strerror(errno));
  int rc;
  do rc = ::flock(fd_, mode == Mode::kWait ? LOCK_EX : LOCK_EX | LOCK_NB);
  while (rc != 0 && errno == EINTR);
  if (rc != 0) {
    const int err = errno;
    if (mode == Mode::kTry && err == EWOULDBLOCK) return;
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(path_ + ": cannot lock: " + std::strerror(err));
  }
  held_ = true;
  // The holder's pid, for the message of a refused second process.
  const std::string pid = std::to_string(static_cast<long>(getpid())) + "\n";
  // A failure leaves the pid unknown (HolderPid 0), not the lock unheld.
  if (::ftruncate(fd_, 0) == 0) (void)!::pwrite(fd_, pid.data(), pid.size(), 0);
}

FileLock::~FileLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the last descriptor releases the lock
}

FileLock::FileLock(FileLock&& other) noexcept
    : path_(std::move(other.path_)), fd_(std::exchange(other.fd_, -1)), held_(std::exchange(other.held_, false)) {}

long FileLock::HolderPid(const std::string& path) {
  std::ifstream in(path);
  long pid = 0;
  if (!(in >> pid)) return 0;
  return pid;
}

}  // namespace agglofit::engine
