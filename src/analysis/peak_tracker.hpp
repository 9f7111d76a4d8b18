#pragma once

// Event detectors (docs/long-runs.md): small types that observe a quantity read-only and
// keep their own state as plain data, so that a run checkpoints them with itself and a
// test feeds them hand-made series.

#include <cstdint>

namespace hfdem {

// The running maximum of a sampled quantity (the borehole pressure, the axial stress)
// and where it was reached. A sample equal to the peak does not move it: the peak is
// the first time the maximum was reached.
struct PeakTracker {
    double value = 0.0;
    std::int64_t step = 0; // the step (or sample index) of the peak
    double time = 0.0;

    // Starts the tracker at a first sample.
    static PeakTracker starting_at(double value, std::int64_t step, double time) {
        return {value, step, time};
    }
    // True when `sample` is a new peak.
    bool observe(double sample, std::int64_t at_step, double at_time) {
        if (!(sample > value))
            return false;
        value = sample;
        step = at_step;
        time = at_time;
        return true;
    }
};

// The fall after a peak: true once the quantity, sampled after the peak's time, is below
// fraction x a positive peak (the hydrofrac's "borehole pressure fell below half its
// peak", spec section 10).
inline bool fell_below_peak(const PeakTracker& peak, double sample, double sample_time,
                            double fraction) {
    return peak.value > 0.0 && peak.time < sample_time && sample < fraction * peak.value;
}

} // namespace hfdem
