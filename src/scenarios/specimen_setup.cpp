#include "scenarios/specimen_setup.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <fmt/format.h>

namespace hfdem {

MechanicsParameters mechanics_parameters(const CaseConfig& config) {
    MechanicsParameters mechanics;
    mechanics.rock = config.rock;
    mechanics.wall = config.wall;
    mechanics.damping = config.damping;
    mechanics.neighbour_skin = config.numerics.neighbour_skin_fraction * config.packing.radius_min;
    mechanics.servo.gain_fraction = config.numerics.servo_gain_fraction;
    mechanics.servo.max_step = config.numerics.servo_max_step_fraction * config.packing.radius_min;
    mechanics.parallel_min_items = config.numerics.parallel_min_items;
    mechanics.step_estimate = config.time.step_estimate;
    return mechanics;
}

FluidParameters fluid_parameters(const CaseConfig& config) {
    FluidParameters fluid;
    fluid.channel = config.fluid.channel;
    fluid.fluid = config.fluid.fluid;
    fluid.inventory = config.fluid.inventory;
    fluid.separation_limit = config.fluid.separation_limit_fraction * config.packing.radius_min;
    fluid.boundaries = config.fluid.boundaries;
    fluid.solver = config.fluid.solver;
    fluid.flow_interval_steps = config.fluid.flow_interval_steps;
    fluid.parallel_min_items = config.numerics.parallel_min_items;
    return fluid;
}

std::vector<std::int32_t> borehole_ring_particles(const Packing& packing) {
    std::vector<std::int32_t> ring;
    for (std::size_t k = 0; k < packing.roles.size(); ++k)
        if (packing.roles[k] == PackingRole::borehole_ring)
            ring.push_back(static_cast<std::int32_t>(k));
    return ring;
}

std::array<bool, 4> confinement_walls(const CaseConfig& config) {
    const bool confined = config.confinement.stress_x > 0.0 && config.confinement.stress_y > 0.0;
    return {confined, confined, confined, confined};
}

Specimen build_specimen(const CaseConfig& config, const std::array<bool, 4>& active_walls) {
    Specimen specimen;
    specimen.packing = pack_specimen(config.packing);
    const Packing& packing = specimen.packing;

    Particles particles;
    particles.reserve(packing.radii.size());
    const double density = config.rock.density * config.time.density_scaling;
    for (std::size_t k = 0; k < packing.radii.size(); ++k)
        particles.add(packing.centres[k], packing.radii[k], density, config.rock.thickness);

    // Walls at the outline's bounding box: the particles of the edge chains touch them.
    double x_lo = 1e300, x_hi = -1e300, y_lo = 1e300, y_hi = -1e300;
    for (std::size_t k = 0; k < particles.size(); ++k) {
        const Vec2 p = particles.position[k];
        const double r = particles.radius[k];
        x_lo = std::min(x_lo, p.x - r);
        x_hi = std::max(x_hi, p.x + r);
        y_lo = std::min(y_lo, p.y - r);
        y_hi = std::max(y_hi, p.y + r);
    }
    Walls walls;
    const double positions[4] = {x_lo, x_hi, y_lo, y_hi};
    for (WallSide side : all_wall_sides) {
        Wall& w = walls[side];
        const auto k = static_cast<std::size_t>(side);
        w.active = active_walls[k];
        w.position = positions[k];
        w.length = (side == WallSide::left || side == WallSide::right) ? y_hi - y_lo : x_hi - x_lo;
    }

    specimen.simulation =
        std::make_unique<Simulation>(std::move(particles), walls, mechanics_parameters(config));
    Simulation& sim = *specimen.simulation;
    sim.bond_touching_pairs(config.packing.contact_tolerance);
    specimen.stable_time_step = sim.stable_time_step();
    if (config.time.time_step) {
        if (*config.time.time_step > specimen.stable_time_step)
            throw InputError({{config.source_file, 0, "time.time_step_s",
                               fmt::format("value {:.4g} s exceeds the stable time step {:.4g} s "
                                           "of this specimen; expected a value <= {:.4g}",
                                           *config.time.time_step, specimen.stable_time_step,
                                           specimen.stable_time_step)}});
        sim.set_time_step(*config.time.time_step);
    } else {
        sim.set_time_step(config.time.safety_factor * specimen.stable_time_step);
    }
    return specimen;
}

} // namespace hfdem
