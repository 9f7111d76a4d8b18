#include "core/stop_signal.hpp"

#include <atomic>
#include <csignal>
#include <unistd.h>

namespace hfdem {

namespace {
// Written by the handler, read by the loop's thread: a lock-free atomic is both
// async-signal-safe and free of data races between threads.
std::atomic<int> stop_request{0};
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void on_stop_signal(int signal) {
    int expected = 0;
    if (stop_request.compare_exchange_strong(expected, signal))
        return;
    // A second signal: the user does not want to wait for the checkpoint.
    static const char message[] = "\nhfdem: second signal, exiting at once without a checkpoint\n";
    const ssize_t ignored = ::write(STDERR_FILENO, message, sizeof message - 1);
    (void)ignored;
    ::_exit(128 + signal);
}
} // namespace

void install_stop_signal_handlers() {
    struct sigaction action {};
    action.sa_handler = on_stop_signal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESTART; // interrupted system calls (file writes) resume
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
}

struct StopSignalScope::Saved {
    struct sigaction interrupt {};
    struct sigaction terminate {};
};

StopSignalScope::StopSignalScope() : saved_(new Saved) {
    sigaction(SIGINT, nullptr, &saved_->interrupt);
    sigaction(SIGTERM, nullptr, &saved_->terminate);
    clear_stop_request();
    install_stop_signal_handlers();
}

StopSignalScope::~StopSignalScope() {
    sigaction(SIGINT, &saved_->interrupt, nullptr);
    sigaction(SIGTERM, &saved_->terminate, nullptr);
    delete saved_;
}

int requested_stop_signal() {
    return stop_request.load();
}

void clear_stop_request() {
    stop_request.store(0);
}

const char* stop_signal_name(int signal) {
    switch (signal) {
    case SIGINT:
        return "SIGINT";
    case SIGTERM:
        return "SIGTERM";
    default:
        return "a signal";
    }
}

} // namespace hfdem
