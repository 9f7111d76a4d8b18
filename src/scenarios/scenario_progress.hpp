#pragma once

// The scenarios' use of the progress line (io/progress_line.hpp) in the phases they
// share.

#include "core/wall_clock.hpp"
#include "io/progress_line.hpp"
#include "simulation/simulation.hpp"

#include <chrono>
#include <functional>

namespace hfdem {

// The confinement reports its progress through its stop-request hook (confine_specimen
// asks it every check interval): phase "confinement", the step count and time. The
// hook still answers the run's stop request.
inline std::function<int()> confinement_progress_hook(ProgressLine& progress, const Simulation& sim,
                                                      std::chrono::steady_clock::time_point start,
                                                      const std::function<int()>& stop_signal) {
    return [&progress, &sim, start, stop_signal]() -> int {
        const double wall = seconds_since(start);
        if (progress.due(wall)) {
            ProgressStatus st;
            st.phase = "confinement";
            st.step = sim.step_count();
            st.time = sim.time();
            progress.update(st, wall);
        }
        return stop_signal ? stop_signal() : 0;
    };
}

} // namespace hfdem
