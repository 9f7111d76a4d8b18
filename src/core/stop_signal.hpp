#pragma once

namespace hfdem {

// SIGINT / SIGTERM as a request to stop (docs/long-runs.md, "Signals"). The first
// signal only sets a flag, which the run loop polls every few hundred steps: it
// then writes a checkpoint and a partial report and the program exits 128 + signal.
// A second signal ends the process at once (_exit(128 + signal)).
void install_stop_signal_handlers();

// 0, or the number of the first SIGINT / SIGTERM received since the handlers were
// installed (or the flag was cleared).
int requested_stop_signal();
void clear_stop_request();

// "SIGINT", "SIGTERM", or "a signal" for any other.
const char* stop_signal_name(int signal);

} // namespace hfdem
