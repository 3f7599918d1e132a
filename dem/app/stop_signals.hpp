#pragma once
// SIGINT (Ctrl-C), SIGTERM (kill, a batch system's time limit) and SIGHUP (the terminal went
// away) all ask a run to stop: the handler only records the signal, and the time loop stops
// at the next step that rebuilds the neighbor list (an exact restart point, docs/restart.md;
// normally a few dozen steps on), writing the final snapshot, the instruments' CSVs, a
// checkpoint and summary.json with status "interrupted". A second signal of the same kind
// stops at once.
#include <string>

namespace burden::app {

class StopSignals {
 public:
  /// Installs the handlers (and ignores SIGXFSZ, so that a file-size limit shows as a failed
  /// write with its errno instead of killing the process).
  StopSignals();
  /// Restores the default actions.
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  /// The signal received (SIGINT, SIGTERM, SIGHUP), 0 while none.
  static int received();
  /// 128 + the signal number, the shell's convention: 130, 143, 129.
  static int exit_code(int signal);
  /// "SIGINT", "SIGTERM", "SIGHUP".
  static std::string name(int signal);
};

}  // namespace burden::app
