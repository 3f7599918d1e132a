#include "dem/app/stop_signals.hpp"

#include <unistd.h>

#include <csignal>
#include <cstring>

namespace burden::app {

namespace {

volatile std::sig_atomic_t g_received = 0;
constexpr int kStopSignals[] = {SIGINT, SIGTERM, SIGHUP};

extern "C" void on_stop_signal(int signal) {
  if (g_received == 0) {
    g_received = signal;
    // Only async-signal-safe calls here: write(2), not the logger. The message comes at once,
    // even when the current step (a large insertion) takes a while to finish.
    const char msg[] =
        "\nburden: stop requested; stepping on to the next neighbor-list rebuild (an exact "
        "restart point), then writing snapshot, checkpoint and summary (send the signal again "
        "to stop at once)\n";
    [[maybe_unused]] const ssize_t n = ::write(STDERR_FILENO, msg, sizeof(msg) - 1);
  }
  std::signal(signal, SIG_DFL);  // a second one of the same kind stops at once
}

}  // namespace

StopSignals::StopSignals() {
  g_received = 0;
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;  // reads and writes in progress continue
  for (int s : kStopSignals) ::sigaction(s, &action, nullptr);
  std::signal(SIGXFSZ, SIG_IGN);
}

StopSignals::~StopSignals() {
  for (int s : kStopSignals) std::signal(s, SIG_DFL);
}

int StopSignals::received() { return g_received; }

int StopSignals::exit_code(int signal) { return 128 + signal; }

std::string StopSignals::name(int signal) {
  switch (signal) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGHUP: return "SIGHUP";
    default: return "signal " + std::to_string(signal);
  }
}

}  // namespace burden::app
