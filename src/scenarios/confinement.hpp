#pragma once

#include "analysis/settling.hpp"
#include "io/case_config.hpp"
#include "scenarios/run_loop.hpp"
#include "simulation/simulation.hpp"

#include <array>
#include <cstdint>
#include <functional>

namespace hfdem {

class RunSession;       // scenarios/run_session.hpp
struct ScenarioSection; // io/checkpoint.hpp

// The confinement phase (spec section 6): the left and bottom walls stay fixed, the
// right and top ones become servo walls whose targets rise linearly over ramp_steps,
// and the phase goes on until every wall's stress is within `tolerance` of its target
// and the kinetic energy is below kinetic_fraction x the walls' work, at
// checks_in_a_row checks check_steps apart; SimulationError when that takes more than
// max_steps. The steps go in bursts: of 100 steps during the ramp (the targets are
// raised at the start of each), then of check_steps, each followed by the check.
//
// Its state, as plain data, is checkpointed with the run: a run stopped while confining
// continues where it was.
struct ConfinementState {
    bool active = false;                    // false: an unconfined case (no phase, 0 steps)
    std::int64_t origin = 0;                // the engine's step count when the phase started
    std::int64_t steps = 0;                 // steps of the phase at the end of the last burst
    std::int64_t burst_end = 0;             // steps of the phase at the end of the current burst
    double burst_ramp = 0.0;                // the fraction of the targets the current burst aims at
    std::array<double, 4> start_position{}; // the walls' positions at the start (work)
    ConfinementEquilibrium equilibrium;
    bool converged = false;
    double worst_relative_error = 0.0; // max over the walls of |sigma - target| / target
    double kinetic_to_work = 0.0;      // kinetic energy / the walls' work sum F dx / 2
};

// How the confinement phase ended (for the reports).
struct ConfinementOutcome {
    std::int64_t steps = 0;
    bool converged = false;
    int stop_signal = 0; // the signal that interrupted it, 0 if none
    double worst_relative_error = 0.0;
    double kinetic_to_work = 0.0;
};
ConfinementOutcome confinement_outcome(const ConfinementState& state, int stop_signal = 0);

// Starts the phase on a specimen inside four active walls: the walls' controls, the
// first burst's targets. Inactive (and nothing changed) for an unconfined case.
ConfinementState start_confinement(Simulation& simulation, const ConfinementConfig& config);

// While it lives, the servo walls move no faster than config.max_wall_speed (the slow
// approach); the case's servo limits come back when it goes, also on an exception.
class ConfinementServo {
  public:
    ConfinementServo(Simulation& simulation, const ConfinementConfig& config);
    ~ConfinementServo();
    ConfinementServo(const ConfinementServo&) = delete;
    ConfinementServo& operator=(const ConfinementServo&) = delete;

  private:
    Simulation& simulation_;
    ServoParameters case_servo_;
};

// Registers the phase's bursts on `loop` (whose step count is the engine's): the check
// at the end of each burst and the next burst's targets; stops the loop with reason
// "confined" at equilibrium.
void schedule_confinement(RunLoop& loop, Simulation& simulation, const ConfinementConfig& config,
                          ConfinementState& state);

// The phase of a run (hydrofrac, permeability) on its own loop, from `state` as it is
// (fresh or restored from a checkpoint): a checkpoint of `section()` whenever the session
// has one due at an output interval, the progress line and the stop-request poll. Nothing
// for an unconfined case, or one whose confinement had converged when it was
// checkpointed. Says how it ended unless interrupted.
LoopOutcome run_confinement_phase(Simulation& simulation, const ConfinementConfig& config,
                                  std::int64_t output_interval, ConfinementState& state,
                                  RunSession& session,
                                  const std::function<ScenarioSection()>& section);

// The whole phase on its own loop (a specimen set up for it, no checkpoints):
// `stop_signal` is asked every stop_poll_steps steps (see RunOptions::stop_signal).
ConfinementOutcome confine_specimen(Simulation& simulation, const ConfinementConfig& config,
                                    const std::function<int()>& stop_signal = {});

} // namespace hfdem
