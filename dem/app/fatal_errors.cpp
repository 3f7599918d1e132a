#include "dem/app/fatal_errors.hpp"

#include <spdlog/spdlog.h>

#include <atomic>
#include <cstdlib>
#include <exception>
#include <new>
#include <thread>

#include "dem/app/commands.hpp"

namespace burden::app {

namespace {

std::function<void(const std::string&, int)> g_record;
std::atomic<bool> g_terminating{false};

[[noreturn]] void on_terminate() {
  // Two threads may fail at once; the second waits for the first to exit.
  if (g_terminating.exchange(true))
    for (;;) std::this_thread::yield();
  std::string reason = "terminated without an exception";
  int code = kExitFailure;
  if (const std::exception_ptr e = std::current_exception()) {
    try {
      std::rethrow_exception(e);
    } catch (const std::bad_alloc&) {
      reason = "out of memory (std::bad_alloc inside a parallel region)";
      code = kExitOutOfMemory;
    } catch (const std::exception& x) {
      reason = x.what();
    } catch (...) {
      reason = "an unknown exception";
    }
  }
  try {
    if (g_record) g_record(reason, code);
    else spdlog::critical("{}", reason);
    spdlog::default_logger()->flush();
  } catch (...) {
  }
  std::_Exit(code);
}

}  // namespace

void install_terminate_handler() { std::set_terminate(on_terminate); }

FailureHook::FailureHook(std::function<void(const std::string&, int)> record) {
  g_record = std::move(record);
}

FailureHook::~FailureHook() { g_record = nullptr; }

}  // namespace burden::app
