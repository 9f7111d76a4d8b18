#pragma once

// The progress of a long run on stderr: phase, step, simulated time, borehole pressure,
// crack counts, steps per second and an ETA where the stop criteria give one. On a
// terminal one line is refreshed in place (carriage return) about twice a second; when
// stderr is not a terminal (a log file, a batch job) a plain line is written every
// 15 s. Quiet prints nothing. Scenarios fill a ProgressStatus; the formatting is a pure
// function (tests/unit/test_progress_line.cpp).

#include <cstdint>
#include <functional>
#include <optional>
#include <ostream>
#include <string>

namespace hfdem {

struct ProgressStatus {
    std::string phase;     // "confinement", "injection", ...
    std::int64_t step = 0; // the engine's step count
    double time = 0.0;     // simulated time of the phase, s
    std::string detail;    // the scenario's own measures (after the time), or empty
    std::optional<double> borehole_pressure; // Pa
    std::optional<double> peak_pressure;     // Pa
    std::optional<std::int64_t> cracks_tensile;
    std::optional<std::int64_t> cracks_shear;
    double steps_per_second = 0.0; // 0: not known yet (left out)
    // Steps left to a known stop criterion (ProgressLine::update turns it into
    // eta_seconds with the measured rate); nullopt: none known.
    std::optional<double> remaining_steps;
    // Wall seconds left; nullopt: unknown (left out, never guessed). `eta_is_bound`: the
    // run may stop earlier (a stop criterion not known in advance): printed "ETA <=".
    std::optional<double> eta_seconds;
    bool eta_is_bound = false;
};

// "[hydrofrac] injection | step 120000 | t 12.000 ms | P 18.42 MPa (peak 18.42) |
// cracks 3 T / 1 S | 5230 steps/s | ETA <= 2m05s". Pure.
std::string format_progress(const std::string& scenario, const ProgressStatus& status);
// 75 -> "1m15s", 3725 -> "1h02m", 9.5 -> "10s" (rounded to whole seconds).
std::string format_duration(double seconds);

class ProgressLine {
  public:
    // `out` null or `quiet`: prints nothing. `terminal`: refresh one line with '\r'
    // every `terminal_interval_s`; otherwise a plain line every `plain_interval_s`.
    ProgressLine(std::ostream* out, std::string scenario, bool terminal, bool quiet,
                 double terminal_interval_s = 0.5, double plain_interval_s = 15.0);
    // For stderr, with isatty() deciding `terminal`.
    static ProgressLine for_stderr(std::string scenario, bool quiet);

    // Also hands each status, at most every `interval_s` of wall time, to `observer` (the
    // Python API's progress callback), printed or not; the status it gets has the steps
    // per second and the ETA filled in as a printed line would.
    void observe(std::function<void(const ProgressStatus&)> observer, double interval_s = 1.0);

    // Whether a line (or the observer's call) is due at wall time `wall_s` (seconds on any steady
    // clock). Cheap: call it as often as you like and build the status only when it says so.
    bool due(double wall_s) const;
    // Prints the status if due (and always for the first call), filling in the steps per
    // second since the previous line when the status has none, and eta_seconds from
    // remaining_steps at that rate.
    void update(ProgressStatus status, double wall_s);
    // A message of its own line (ends a refreshed line first).
    void message(const std::string& text);
    // Ends a refreshed line with a newline (call before other output and at the end).
    void finish();
    bool quiet() const { return out_ == nullptr; }

  private:
    std::ostream* out_ = nullptr;
    std::string scenario_;
    bool terminal_ = false;
    double interval_s_ = 15.0;
    bool printed_ = false;
    bool open_line_ = false; // a refreshed line without its newline yet
    std::size_t last_length_ = 0;
    double last_wall_s_ = 0.0;
    std::function<void(const ProgressStatus&)> observer_;
    double observer_interval_s_ = 1.0;
    bool observed_ = false;
    double last_observed_s_ = 0.0;
    double last_rate_wall_s_ = 0.0; // the previous status's wall time and step, for the rate
    std::int64_t last_rate_step_ = 0;
    bool rated_ = false;

    bool line_due(double wall_s) const;
    bool observer_due(double wall_s) const;
    void print(const ProgressStatus& status, double wall_s);
};

} // namespace hfdem
