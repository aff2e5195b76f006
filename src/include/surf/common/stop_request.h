// A polite stop for long runs: after install_stop_handlers(), SIGINT (Ctrl-C) and SIGTERM (e.g. `timeout`, a
// job scheduler) only set a flag, which surf_run checks between steps: it then saves a checkpoint there and exits,
// so `--resume` continues from that step. The handler resets itself, so a second signal ends the process at once
// (without a checkpoint), as it would without the handler. SIGPIPE is then ignored: a reader of the output that
// has gone (a closed terminal, `| head`) must not end a run before its checkpoint.
#pragma once

namespace surf {

void install_stop_handlers();
bool stop_requested();
int stop_signal();  // the signal that asked for the stop, 0 if none
// Forgets a request (tests).
void clear_stop_request();

}  // namespace surf
