#include "scenarios/confinement.hpp"

#include "core/error.hpp"
#include "scenarios/run_session.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace hfdem {

namespace {

double target(const ConfinementConfig& config, WallSide side) {
    return side == WallSide::left || side == WallSide::right ? config.stress_x : config.stress_y;
}

// The burst that starts at state.steps: its length, and the servo targets it aims at
// (they rise linearly over ramp_steps, updated at every burst of the ramp).
void begin_burst(Simulation& simulation, const ConfinementConfig& config, ConfinementState& state) {
    const std::int64_t burst = std::min<std::int64_t>(
        state.steps < config.ramp_steps ? 100 : config.check_steps, config.max_steps - state.steps);
    state.burst_ramp = config.ramp_steps > 0
                           ? std::min(1.0, static_cast<double>(state.steps + burst) /
                                               static_cast<double>(config.ramp_steps))
                           : 1.0;
    state.burst_end = state.steps + burst;
    for (WallSide side : {WallSide::right, WallSide::top})
        simulation.walls()[side].target_stress = state.burst_ramp * target(config, side);
}

// The end of a burst: after the ramp, the equilibrium check (every wall at its target
// and the specimen no longer ringing: its kinetic energy a small fraction of the elastic
// work the walls put in). True at equilibrium.
bool end_burst(const Simulation& simulation, const ConfinementConfig& config,
               ConfinementState& state) {
    state.steps = state.burst_end;
    if (state.burst_ramp < 1.0)
        return false;
    double worst = 0.0, work = 0.0;
    for (WallSide side : all_wall_sides) {
        const Wall& wall = simulation.walls()[side];
        worst = std::max(worst, std::abs(simulation.wall_stress(side) - target(config, side)) /
                                    target(config, side));
        work += 0.5 * std::abs(wall.normal_force) *
                std::abs(wall.position - state.start_position[static_cast<std::size_t>(side)]);
    }
    state.worst_relative_error = worst;
    state.kinetic_to_work = work > 0.0 ? simulation.kinetic_energy() / work : 1.0;
    return state.equilibrium.observe(worst, state.kinetic_to_work);
}

} // namespace

ConfinementOutcome confinement_outcome(const ConfinementState& state, int stop_signal) {
    return {state.steps, state.converged, stop_signal, state.worst_relative_error,
            state.kinetic_to_work};
}

ConfinementState start_confinement(Simulation& simulation, const ConfinementConfig& config) {
    ConfinementState state;
    if (!(config.stress_x > 0.0 && config.stress_y > 0.0))
        return state;
    state.active = true;
    state.origin = simulation.step_count();
    state.equilibrium = {config.tolerance, config.kinetic_fraction, config.checks_in_a_row, 0};
    // Spec section 6: left and bottom walls fixed, right and top servo-controlled.
    for (WallSide side : all_wall_sides) {
        Wall& wall = simulation.walls()[side];
        if (!wall.active)
            throw SimulationError(fmt::format(
                "confinement needs four active walls; the {} wall is not", wall_name(side)));
        state.start_position[static_cast<std::size_t>(side)] = wall.position;
        const bool servo = side == WallSide::right || side == WallSide::top;
        wall.control = servo ? WallControl::servo : WallControl::fixed;
        wall.target_stress = 0.0;
    }
    begin_burst(simulation, config, state);
    return state;
}

ConfinementServo::ConfinementServo(Simulation& simulation, const ConfinementConfig& config)
    : simulation_(simulation), case_servo_(simulation.parameters().servo) {
    ServoParameters approach = case_servo_;
    approach.max_step =
        std::min(case_servo_.max_step, config.max_wall_speed * simulation.time_step());
    simulation_.set_servo_parameters(approach);
}

ConfinementServo::~ConfinementServo() {
    simulation_.set_servo_parameters(case_servo_);
}

void schedule_confinement(RunLoop& loop, Simulation& simulation, const ConfinementConfig& config,
                          ConfinementState& state) {
    loop.after_step(
        [&state](std::int64_t step) { return step - state.origin == state.burst_end; },
        [&loop, &simulation, &config, &state] {
            if (end_burst(simulation, config, state)) {
                state.converged = true;
                loop.stop("confined");
                return;
            }
            if (state.steps >= config.max_steps)
                throw SimulationError(fmt::format(
                    "confinement: the specimen did not settle within {} steps (worst wall "
                    "{:.3g} % off its target, tolerance {:.3g} %; kinetic energy {:.3g} x the "
                    "wall work, limit {:.3g}); raise confinement.max_steps or the tolerances",
                    config.max_steps, 100.0 * state.worst_relative_error, 100.0 * config.tolerance,
                    state.kinetic_to_work, config.kinetic_fraction));
            begin_burst(simulation, config, state);
        });
}

LoopOutcome run_confinement_phase(Simulation& simulation, const ConfinementConfig& config,
                                  std::int64_t output_interval, ConfinementState& state,
                                  RunSession& session,
                                  const std::function<ScenarioSection()>& section) {
    if (!state.active || state.converged)
        return {};
    const ConfinementServo approach(simulation, config);
    RunLoop loop([&] { simulation.step(); }, [&] { return simulation.step_count(); });
    schedule_confinement(loop, simulation, config, state);
    // Not at the step it converges (the loop is stopping): the recorder would still be in
    // the confinement, whose last burst has ended.
    loop.after_step(every_steps(output_interval), [&] {
        if (!loop.stopping() && session.checkpoint_due(simulation.step_count()))
            session.write_checkpoint(simulation, section());
    });
    session.poll_stop_request(loop, [&](double wall) {
        ProgressStatus st;
        st.phase = "confinement";
        st.step = simulation.step_count();
        st.time = simulation.time();
        session.progress().update(st, wall);
    });
    const LoopOutcome outcome = loop.run();
    if (!outcome.interrupted())
        session.progress().message(
            fmt::format("confined in {} steps (walls within {:.2g} % of their targets)",
                        state.steps, 100.0 * state.worst_relative_error));
    return outcome;
}

ConfinementOutcome confine_specimen(Simulation& simulation, const ConfinementConfig& config,
                                    const std::function<int()>& stop_signal) {
    ConfinementState state = start_confinement(simulation, config);
    if (!state.active)
        return {};
    const ConfinementServo approach(simulation, config);
    RunLoop loop([&] { simulation.step(); }, [&] { return simulation.step_count(); });
    schedule_confinement(loop, simulation, config, state);
    if (stop_signal)
        loop.after_step(every_steps(stop_poll_steps), [&] {
            if (const int signal = stop_signal(); signal != 0)
                loop.interrupt(signal);
        });
    return confinement_outcome(state, loop.run().stop_signal);
}

} // namespace hfdem
