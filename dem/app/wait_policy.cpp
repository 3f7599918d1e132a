#include "dem/app/wait_policy.hpp"

#include <unistd.h>

#include <cstdlib>

namespace burden::app {

void choose_omp_wait_policy(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") || std::getenv("GOMP_SPINCOUNT")) return;
  if (setenv("GOMP_SPINCOUNT", kDefaultSpinCount, 1) != 0) return;
  // The same binary, whatever argv[0] says (a relative path, a symlink, PATH lookup).
  execv("/proc/self/exe", argv);
  // Only reached if the exec failed (no /proc): run on with the runtime's default. The
  // variable stays set for any child process, which then starts with the short spin.
}

}  // namespace burden::app
