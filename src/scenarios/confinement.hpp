#pragma once

#include "io/case_config.hpp"
#include "simulation/simulation.hpp"

#include <cstdint>
#include <functional>

namespace hfdem {

// How the confinement phase ended.
struct ConfinementOutcome {
    std::int64_t steps = 0;
    bool converged = false;
    int stop_signal = 0;               // the signal that interrupted it, 0 if none
    double worst_relative_error = 0.0; // max over the walls of |sigma - target| / target
    double kinetic_to_work = 0.0;      // kinetic energy / the walls' work sum F dx / 2
};

// Brings a specimen inside four active walls to the confining stresses of the case
// (spec section 6): the left and bottom walls stay fixed, the right and top ones become
// servo walls whose targets rise linearly over ramp_steps, and the run goes on until
// every wall's stress is within `tolerance` of its target and the kinetic energy is
// below kinetic_fraction x the walls' work, at `checks_in_a_row` checks `check_steps`
// apart. Throws SimulationError when that
// takes more than max_steps. Does nothing (0 steps) for an unconfined case.
// `stop_signal` is asked at every check and every 100 steps of the ramp (see
// RunOptions::stop_signal).
ConfinementOutcome confine_specimen(Simulation& simulation, const ConfinementConfig& config,
                                    const std::function<int()>& stop_signal = {});

} // namespace hfdem
