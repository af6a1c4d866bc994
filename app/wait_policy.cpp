#include "wait_policy.h"

#include <unistd.h>

#include <cstdlib>

namespace agglofit::app {

void RestartWithWaitPolicy(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") || std::getenv("GOMP_SPINCOUNT")) return;
  if (setenv("GOMP_SPINCOUNT", kSpinCount, 1) != 0) return;
  execv("/proc/self/exe", argv);
  unsetenv("GOMP_SPINCOUNT");  // the restart failed: this process's runtime has its defaults
}

}  // namespace agglofit::app
