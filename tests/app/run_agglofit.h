#pragma once
// Runs the agglofit command line built with the tests (AGGLOFIT_BINARY), at most 60 s, and returns its
// exit status and everything it printed (stdout and stderr together).
#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace agglofit::testing {

struct CommandResult {
  int status = -1;     // exit status; -1 when it did not exit normally or could not start
  std::string output;  // stdout and stderr
};

inline CommandResult RunAgglofit(const std::string& args) {
  CommandResult r;
  const std::string cmd = "timeout 60 " + std::string(AGGLOFIT_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  for (std::size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) r.output.append(buf, n);
  const int w = pclose(p);
  r.status = WIFEXITED(w) ? WEXITSTATUS(w) : -1;
  return r;
}

}  // namespace agglofit::testing
