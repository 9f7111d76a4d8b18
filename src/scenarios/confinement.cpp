#include "scenarios/confinement.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace hfdem {

ConfinementOutcome confine_specimen(Simulation& simulation, const ConfinementConfig& config,
                                    const std::function<int()>& stop_signal) {
    ConfinementOutcome outcome;
    if (!(config.stress_x > 0.0 && config.stress_y > 0.0))
        return outcome;
    for (WallSide side : all_wall_sides) {
        Wall& wall = simulation.walls()[side];
        if (!wall.active)
            throw SimulationError(fmt::format(
                "confinement needs four active walls; the {} wall is not", wall_name(side)));
        wall.control = WallControl::servo;
        wall.target_stress =
            side == WallSide::left || side == WallSide::right ? config.stress_x : config.stress_y;
    }
    std::int64_t in_a_row = 0;
    while (outcome.steps < config.max_steps) {
        simulation.run(config.check_steps);
        outcome.steps += config.check_steps;
        double worst = 0.0;
        for (WallSide side : all_wall_sides) {
            const Wall& wall = simulation.walls()[side];
            worst = std::max(worst, std::abs(simulation.wall_stress(side) - wall.target_stress) /
                                        wall.target_stress);
        }
        outcome.worst_relative_error = worst;
        in_a_row = worst <= config.tolerance ? in_a_row + 1 : 0;
        if (in_a_row >= config.checks_in_a_row) {
            outcome.converged = true;
            return outcome;
        }
        if (stop_signal && (outcome.stop_signal = stop_signal()) != 0)
            return outcome;
    }
    throw SimulationError(fmt::format(
        "confinement: the wall stresses did not settle within {} steps (worst wall {:.3g} % "
        "off its target, tolerance {:.3g} %); raise confinement.max_steps or the tolerance",
        config.max_steps, 100.0 * outcome.worst_relative_error, 100.0 * config.tolerance));
}

} // namespace hfdem
