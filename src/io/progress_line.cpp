#include "io/progress_line.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <iostream>
#include <unistd.h>

namespace hfdem {

std::string format_duration(double seconds) {
    const auto s = static_cast<std::int64_t>(std::llround(std::max(0.0, seconds)));
    if (s < 60)
        return fmt::format("{}s", s);
    if (s < 3600)
        return fmt::format("{}m{:02}s", s / 60, s % 60);
    return fmt::format("{}h{:02}m", s / 3600, (s % 3600) / 60);
}

std::string format_progress(const std::string& scenario, const ProgressStatus& st) {
    std::string line =
        fmt::format("[{}] {} | step {} | t {:.3f} ms", scenario, st.phase, st.step, 1e3 * st.time);
    if (!st.detail.empty())
        line += " | " + st.detail;
    if (st.borehole_pressure) {
        line += fmt::format(" | P {:.2f} MPa", *st.borehole_pressure / 1e6);
        if (st.peak_pressure)
            line += fmt::format(" (peak {:.2f})", *st.peak_pressure / 1e6);
    }
    if (st.cracks_tensile && st.cracks_shear)
        line += fmt::format(" | cracks {} T / {} S", *st.cracks_tensile, *st.cracks_shear);
    if (st.steps_per_second > 0.0 && std::isfinite(st.steps_per_second))
        line += fmt::format(" | {:.0f} steps/s", st.steps_per_second);
    if (st.eta_seconds && std::isfinite(*st.eta_seconds) && *st.eta_seconds >= 0.0)
        line += fmt::format(" | ETA {}{}", st.eta_is_bound ? "<= " : "",
                            format_duration(*st.eta_seconds));
    return line;
}

ProgressLine::ProgressLine(std::ostream* out, std::string scenario, bool terminal, bool quiet,
                           double terminal_interval_s, double plain_interval_s)
    : out_(quiet ? nullptr : out), scenario_(std::move(scenario)), terminal_(terminal),
      interval_s_(terminal ? terminal_interval_s : plain_interval_s) {}

ProgressLine ProgressLine::for_stderr(std::string scenario, bool quiet) {
    return ProgressLine(&std::cerr, std::move(scenario), isatty(fileno(stderr)) != 0, quiet);
}

void ProgressLine::observe(std::function<void(const ProgressStatus&)> observer, double interval_s) {
    observer_ = std::move(observer);
    observer_interval_s_ = interval_s;
}

bool ProgressLine::line_due(double wall_s) const {
    return out_ != nullptr && (!printed_ || wall_s - last_wall_s_ >= interval_s_);
}

bool ProgressLine::observer_due(double wall_s) const {
    return observer_ && (!observed_ || wall_s - last_observed_s_ >= observer_interval_s_);
}

bool ProgressLine::due(double wall_s) const {
    return line_due(wall_s) || observer_due(wall_s);
}

void ProgressLine::update(ProgressStatus status, double wall_s) {
    const bool line = line_due(wall_s), observe = observer_due(wall_s);
    if (!line && !observe)
        return;
    if (status.steps_per_second <= 0.0 && rated_ && wall_s > last_rate_wall_s_ &&
        status.step > last_rate_step_)
        status.steps_per_second =
            static_cast<double>(status.step - last_rate_step_) / (wall_s - last_rate_wall_s_);
    if (!status.eta_seconds && status.remaining_steps && status.steps_per_second > 0.0)
        status.eta_seconds = std::max(0.0, *status.remaining_steps) / status.steps_per_second;
    rated_ = true;
    last_rate_wall_s_ = wall_s;
    last_rate_step_ = status.step;
    if (observe) {
        observed_ = true;
        last_observed_s_ = wall_s;
        observer_(status);
    }
    if (!line)
        return;
    print(status, wall_s);
}

void ProgressLine::print(const ProgressStatus& status, double wall_s) {
    const std::string line = format_progress(scenario_, status);
    if (terminal_) {
        // Pad over what is left of a longer previous line.
        const std::size_t pad = last_length_ > line.size() ? last_length_ - line.size() : 0;
        *out_ << '\r' << line << std::string(pad, ' ') << std::flush;
        open_line_ = true;
    } else {
        *out_ << line << '\n' << std::flush;
    }
    last_length_ = line.size();
    printed_ = true;
    last_wall_s_ = wall_s;
}

void ProgressLine::message(const std::string& text) {
    if (out_ == nullptr)
        return;
    finish();
    *out_ << "[" << scenario_ << "] " << text << '\n' << std::flush;
}

void ProgressLine::finish() {
    if (out_ != nullptr && open_line_) {
        *out_ << '\n' << std::flush;
        open_line_ = false;
        last_length_ = 0;
    }
}

} // namespace hfdem
