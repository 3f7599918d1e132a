#include "dem/app/wait_policy.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace burden::app {

SpinChoice choose_spin(int other_runnable, bool long_spin_when_idle) {
  if (!long_spin_when_idle) return {kShortSpinCount, "short spin (shares the cores with the gas solve)"};
  if (other_runnable < 0) return {kShortSpinCount, "short spin (machine load unknown)"};
  if (other_runnable == 0) return {kIdleSpinCount, "long spin (no other runnable thread at start)"};
  return {kShortSpinCount,
          "short spin (" + std::to_string(other_runnable) + " other runnable thread(s) at start)"};
}

int other_runnable_threads() {
  constexpr int kReads = 5;
  int others[kReads];
  for (int k = 0; k < kReads; ++k) {
    std::FILE* f = std::fopen("/proc/loadavg", "r");
    if (!f) return -1;
    double load1 = 0, load5 = 0, load15 = 0;
    int running = 0, total = 0;
    const int got = std::fscanf(f, "%lf %lf %lf %d/%d", &load1, &load5, &load15, &running, &total);
    std::fclose(f);
    if (got != 5 || running < 1) return -1;
    others[k] = running - 1;  // the count includes the reader
    if (k + 1 < kReads) usleep(2000);
  }
  std::sort(others, others + kReads);
  return others[kReads / 2];
}

void choose_omp_wait_policy(char** argv, bool long_spin_when_idle) {
  if (std::getenv("OMP_WAIT_POLICY") || std::getenv("GOMP_SPINCOUNT")) return;
  const SpinChoice choice =
      choose_spin(long_spin_when_idle ? other_runnable_threads() : -1, long_spin_when_idle);
  if (setenv("GOMP_SPINCOUNT", choice.spin_count, 1) != 0) return;
  setenv("BURDEN_SPIN_CHOICE", choice.why.c_str(), 1);
  // The same binary, whatever argv[0] says (a relative path, a symlink, PATH lookup).
  execv("/proc/self/exe", argv);
  // Only reached if the exec failed (no /proc): run on with the runtime's default. The
  // variable stays set for any child process, which then starts with the chosen spin.
}

}  // namespace burden::app
