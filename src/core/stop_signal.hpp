#pragma once

namespace hfdem {

// SIGINT / SIGTERM as a request to stop (docs/long-runs.md, "Signals"). The first
// signal only sets a flag, which the run loop polls every few hundred steps: it
// then writes a checkpoint and a partial report and the program exits 128 + signal.
// A second signal ends the process at once (_exit(128 + signal)).
void install_stop_signal_handlers();

// The handlers for the life of the object, the stop request cleared, and on
// destruction the handlers that were there before (a host program's own, such as the
// Python interpreter's SIGINT handler, when hfdem runs inside it).
class StopSignalScope {
  public:
    StopSignalScope();
    ~StopSignalScope();
    StopSignalScope(const StopSignalScope&) = delete;
    StopSignalScope& operator=(const StopSignalScope&) = delete;

  private:
    struct Saved;
    Saved* saved_;
};

// 0, or the number of the first SIGINT / SIGTERM received since the handlers were
// installed (or the flag was cleared).
int requested_stop_signal();
void clear_stop_request();

// "SIGINT", "SIGTERM", or "a signal" for any other.
const char* stop_signal_name(int signal);

} // namespace hfdem
