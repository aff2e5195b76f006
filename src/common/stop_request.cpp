#include "surf/common/stop_request.h"

#include <signal.h>
#include <unistd.h>

#include <csignal>
#include <cstring>

namespace surf {

namespace {

volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_stop_signal(int signal) {
  g_signal = signal;
  // write(2) is async-signal-safe; the step (a feedback round, a pixel update) in progress ends first.
  static const char kMessage[] =
      "\nstopping after the current step (a feedback round in progress ends first), then saving a checkpoint; "
      "a second signal quits at once without one\n";
  const ssize_t ignored = write(STDERR_FILENO, kMessage, sizeof(kMessage) - 1);
  (void)ignored;
}

}  // namespace

void install_stop_handlers() {
  struct sigaction action;
  std::memset(&action, 0, sizeof(action));
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND | SA_RESTART;  // one polite request; blocking calls carry on
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  // A reader of the output that has gone (a closed terminal, `| head`) must not end the run before its
  // checkpoint: writes to it fail instead.
  std::signal(SIGPIPE, SIG_IGN);
}

bool stop_requested() { return g_signal != 0; }

int stop_signal() { return static_cast<int>(g_signal); }

void clear_stop_request() { g_signal = 0; }

}  // namespace surf
