#include "progress_line.h"

#include <unistd.h>

#include <cstdarg>
#include <vector>

namespace agglofit::app {

namespace {
constexpr const char* kEraseLine = "\r\033[K";
}

ProgressLine::ProgressLine(std::FILE* out, bool terminal, double log_seconds)
    : out_(out), terminal_(terminal), log_seconds_(log_seconds) {}

void ProgressLine::Status(const std::string& text) {
  std::lock_guard lock(mutex_);
  if (terminal_) {
    std::fprintf(out_, "%s%s", kEraseLine, text.c_str());
    status_shown_ = true;
  } else {
    const auto now = std::chrono::steady_clock::now();
    if (status_logged_ && std::chrono::duration<double>(now - last_status_).count() < log_seconds_) return;
    std::fprintf(out_, "%s\n", text.c_str());
    status_logged_ = true;
    last_status_ = now;
  }
  std::fflush(out_);
}

void ProgressLine::Line(const std::string& text) {
  std::lock_guard lock(mutex_);
  std::fprintf(out_, "%s%s\n", status_shown_ ? kEraseLine : "", text.c_str());
  status_shown_ = false;
  std::fflush(out_);
}

void ProgressLine::Clear() {
  std::lock_guard lock(mutex_);
  if (status_shown_) std::fprintf(out_, "%s", kEraseLine);
  status_shown_ = false;
  std::fflush(out_);
}

ProgressLine& StderrProgress() {
  static ProgressLine line(stderr, isatty(fileno(stderr)) != 0);
  return line;
}

std::string Printf(const char* format, ...) {
  va_list args;
  va_start(args, format);
  va_list copy;
  va_copy(copy, args);
  const int n = std::vsnprintf(nullptr, 0, format, copy);
  va_end(copy);
  std::vector<char> buf(static_cast<std::size_t>(n > 0 ? n : 0) + 1);
  std::vsnprintf(buf.data(), buf.size(), format, args);
  va_end(args);
  return std::string(buf.data(), static_cast<std::size_t>(n > 0 ? n : 0));
}

}  // namespace agglofit::app
