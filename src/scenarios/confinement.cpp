#include "scenarios/confinement.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/format.h>

namespace hfdem {

ConfinementOutcome confine_specimen(Simulation& simulation, const ConfinementConfig& config,
                                    const std::function<int()>& stop_signal) {
    ConfinementOutcome outcome;
    if (!(config.stress_x > 0.0 && config.stress_y > 0.0))
        return outcome;
    // Spec section 6: left and bottom walls fixed, right and top servo-controlled.
    std::array<double, 4> start_position{};
    for (WallSide side : all_wall_sides) {
        Wall& wall = simulation.walls()[side];
        if (!wall.active)
            throw SimulationError(fmt::format(
                "confinement needs four active walls; the {} wall is not", wall_name(side)));
        start_position[static_cast<std::size_t>(side)] = wall.position;
        const bool servo = side == WallSide::right || side == WallSide::top;
        wall.control = servo ? WallControl::servo : WallControl::fixed;
        wall.target_stress = 0.0;
    }
    const auto target = [&](WallSide side) {
        return side == WallSide::left || side == WallSide::right ? config.stress_x
                                                                 : config.stress_y;
    };
    // A slow approach: the wall speed capped at max_wall_speed (the case's servo limit
    // is restored at the end, also when this throws).
    const ServoParameters case_servo = simulation.parameters().servo;
    ServoParameters approach = case_servo;
    approach.max_step =
        std::min(case_servo.max_step, config.max_wall_speed * simulation.time_step());
    simulation.set_servo_parameters(approach);
    struct Restore {
        Simulation& sim;
        ServoParameters servo;
        ~Restore() { sim.set_servo_parameters(servo); }
    } restore{simulation, case_servo};
    std::int64_t in_a_row = 0;
    while (outcome.steps < config.max_steps) {
        // The targets rise linearly over ramp_steps, updated every 100 steps.
        const std::int64_t burst =
            std::min<std::int64_t>(outcome.steps < config.ramp_steps ? 100 : config.check_steps,
                                   config.max_steps - outcome.steps);
        const double ramp = config.ramp_steps > 0
                                ? std::min(1.0, static_cast<double>(outcome.steps + burst) /
                                                    static_cast<double>(config.ramp_steps))
                                : 1.0;
        for (WallSide side : {WallSide::right, WallSide::top})
            simulation.walls()[side].target_stress = ramp * target(side);
        simulation.run(burst);
        outcome.steps += burst;
        if (ramp < 1.0) {
            // The stop request (and the caller's progress report, which rides on it) is
            // looked at during the ramp too.
            if (stop_signal && (outcome.stop_signal = stop_signal()) != 0)
                return outcome;
            continue;
        }
        // Equilibrium: every wall at its target and the specimen no longer ringing (its
        // kinetic energy a small fraction of the elastic work the walls put in).
        double worst = 0.0, work = 0.0;
        for (WallSide side : all_wall_sides) {
            const Wall& wall = simulation.walls()[side];
            worst = std::max(worst,
                             std::abs(simulation.wall_stress(side) - target(side)) / target(side));
            work += 0.5 * std::abs(wall.normal_force) *
                    std::abs(wall.position - start_position[static_cast<std::size_t>(side)]);
        }
        outcome.worst_relative_error = worst;
        outcome.kinetic_to_work = work > 0.0 ? simulation.kinetic_energy() / work : 1.0;
        const bool still = outcome.kinetic_to_work <= config.kinetic_fraction;
        in_a_row = worst <= config.tolerance && still ? in_a_row + 1 : 0;
        if (in_a_row >= config.checks_in_a_row) {
            outcome.converged = true;
            return outcome;
        }
        if (stop_signal && (outcome.stop_signal = stop_signal()) != 0)
            return outcome;
    }
    throw SimulationError(fmt::format(
        "confinement: the specimen did not settle within {} steps (worst wall {:.3g} % off its "
        "target, tolerance {:.3g} %; kinetic energy {:.3g} x the wall work, limit {:.3g}); raise "
        "confinement.max_steps or the tolerances",
        config.max_steps, 100.0 * outcome.worst_relative_error, 100.0 * config.tolerance,
        outcome.kinetic_to_work, config.kinetic_fraction));
}

} // namespace hfdem
