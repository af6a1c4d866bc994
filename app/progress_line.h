#pragma once
// Progress on a stream (stderr) for every command. On a terminal the status line is redrawn in
// place ("\r\033[K"); in a file or a pipe each status is a plain line ending in a newline, with no
// escape codes, and at most one status every `log_seconds` so that a log stays short. Lines written
// with Line() are kept either way (on a terminal they first erase the status line).
#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>

namespace agglofit::app {

class ProgressLine {
 public:
  ProgressLine(std::FILE* out, bool terminal, double log_seconds = 10.0);
  // A transient status: replaced by the next one.
  void Status(const std::string& text);
  // A line that stays: results, warnings, the end of a stage.
  void Line(const std::string& text);
  // Erases a status line still shown on a terminal (nothing to do elsewhere).
  void Clear();
  bool terminal() const { return terminal_; }

 private:
  std::FILE* out_;
  bool terminal_;
  double log_seconds_;
  bool status_shown_ = false, status_logged_ = false;
  std::chrono::steady_clock::time_point last_status_{};
  std::mutex mutex_;  // progress may come from several threads
};

// The progress of this process on stderr (a terminal or not, as isatty says).
ProgressLine& StderrProgress();

// printf-style formatting into a string, for the lines above.
[[gnu::format(printf, 1, 2)]] std::string Printf(const char* format, ...);

}  // namespace agglofit::app
