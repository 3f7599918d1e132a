#pragma once
// The last line of defence: an exception that cannot be caught where it is thrown (a
// std::bad_alloc inside an OpenMP parallel region, which may not leave the region) calls
// std::terminate. The handler installed here still records the failure in summary.json
// through the running run's hook, flushes the log, and exits with 3 (out of memory) or 1
// instead of aborting with 134.
#include <functional>
#include <string>

namespace burden::app {

/// Installs the std::terminate handler (once, from main).
void install_terminate_handler();

/// While a run is stepping: how to record a failure (reason, exit code) in its summary.
class FailureHook {
 public:
  explicit FailureHook(std::function<void(const std::string&, int)> record);
  ~FailureHook();
  FailureHook(const FailureHook&) = delete;
  FailureHook& operator=(const FailureHook&) = delete;
};

}  // namespace burden::app
