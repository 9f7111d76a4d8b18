#include "scenarios/permeability_test.hpp"

#include "core/constants.hpp"
#include "core/error.hpp"
#include "core/wall_clock.hpp"
#include "hfdem/version.hpp"
#include "io/checkpoint.hpp"
#include "scenarios/confinement.hpp"
#include "scenarios/scenario_progress.hpp"
#include "scenarios/specimen_setup.hpp"
#include "simulation/numerical_guard.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <iostream>
#include <iterator>
#include <omp.h>

namespace hfdem {

namespace {

// The flows through the inlet (left) and outlet (right) sides in the last fluid step.
struct SideFlows {
    double in = 0.0;  // m^3/s into the specimen through the left side
    double out = 0.0; // m^3/s out through the right side
};
SideFlows side_flows(const FluidCoupling& fluid) {
    const auto& rate = fluid.side_inflow_rate();
    return {rate[static_cast<std::size_t>(WallSide::left)],
            -rate[static_cast<std::size_t>(WallSide::right)]};
}

// E26 for a flow Q across the specimen.
struct Geometry {
    double length = 0.0; // W, along the flow (x)
    double height = 0.0; // H
    double thickness = 1.0;
    double pressure_drop = 0.0; // P_in - P_out
};
double permeability(double flow, double viscosity, const Geometry& g) {
    return flow * viscosity * g.length / (g.height * g.thickness * g.pressure_drop);
}

struct SteadyPhase {
    SideFlows flows;
    double fluid_time = 0.0; // fluid time the phase took to reach steady state, s
    std::int64_t steps = 0;
    bool steady = false;
    int stop_signal = 0;
};

// Fluid-only implicit steps from dt0, growing by `growth`, until the inflow equals the
// outflow and no longer changes (both within tolerance x Q_in).
SteadyPhase run_to_steady_state(Simulation& sim, const PermeabilityConfig& config, double dt0,
                                const Geometry& geometry, const char* phase, std::string& csv,
                                const RunOptions& options) {
    SteadyPhase result;
    FluidCoupling& fluid = sim.fluid();
    const double start_time = fluid.time();
    double dt = dt0;
    double previous_in = 0.0;
    auto it = std::back_inserter(csv);
    while (result.steps < config.max_fluid_steps) {
        sim.step_fluid_only(dt);
        ++result.steps;
        result.flows = side_flows(fluid);
        const double q_in = result.flows.in, q_out = result.flows.out;
        const FluidBalanceReport balance = fluid.balance_report();
        fmt::format_to(
            it, "{},{},{:.9g},{:.6g},{:.9g},{:.9g},{:.9g},{:.6g},{:.9g}\n", phase, result.steps,
            fluid.time(), dt, q_in, q_out,
            permeability(0.5 * (q_in + q_out), fluid.parameters().fluid.viscosity, geometry),
            balance.relative_error, balance.stored);
        if (!std::isfinite(q_in) || !std::isfinite(q_out))
            throw SimulationError(fmt::format("permeability test: non-finite flow after {} "
                                              "fluid steps ({} phase)",
                                              result.steps, phase));
        const double tolerance = config.steady_tolerance * std::abs(q_in);
        if (q_in > 0.0 && std::abs(q_in - q_out) <= tolerance &&
            std::abs(q_in - previous_in) <= tolerance) {
            result.steady = true;
            break;
        }
        previous_in = q_in;
        dt *= config.fluid_step_growth;
        if (options.stop_signal && (result.stop_signal = options.stop_signal()) != 0)
            break;
    }
    result.fluid_time = fluid.time() - start_time;
    return result;
}

// The mean over the channels of w^3 / (12 L_p): the permeability of a square lattice
// of these channels (k = C mu / t for unit spacing), for the report's orientation.
double lattice_estimate(const FluidCoupling& fluid, const Particles& particles) {
    const auto apertures = fluid.aperture();
    const auto channels = fluid.network().channels();
    if (channels.empty())
        return 0.0;
    double sum = 0.0;
    for (std::size_t k = 0; k < channels.size(); ++k) {
        const double l = channel_length(particles.radius[static_cast<std::size_t>(channels[k].i)],
                                        particles.radius[static_cast<std::size_t>(channels[k].j)]);
        sum += apertures[k] * apertures[k] * apertures[k] / (12.0 * l);
    }
    return sum / static_cast<double>(channels.size());
}

} // namespace

ScenarioResult run_permeability(const CaseConfig& config, const RunOptions& options) {
    if (options.resume)
        throw CheckpointError(
            "the permeability test keeps no checkpoints (its fluid-only phases take minutes, not "
            "hours): run it again with --overwrite");
    const auto start = std::chrono::steady_clock::now();
    omp_set_num_threads(options.threads);
    Specimen specimen = build_specimen(config, confinement_walls(config));
    Simulation& sim = *specimen.simulation;
    ProgressLine progress = ProgressLine::for_stderr("permeability", options.quiet);
    const auto say = [&](const std::string& line) { progress.message(line); };
    say(fmt::format("{} particles, {} bonds, dt = {:.3g} s", sim.particles().size(),
                    sim.bonds().size(), sim.time_step()));

    ScenarioResult r;
    const ConfinementOutcome confinement =
        confine_specimen(sim, config.confinement,
                         confinement_progress_hook(progress, sim, start, options.stop_signal));
    if (confinement.steps > 0)
        say(fmt::format("confined in {} steps (walls within {:.2g} % of their targets)",
                        confinement.steps, 100.0 * confinement.worst_relative_error));

    const SpecimenShape& shape = config.packing.shape;
    sim.enable_fluid(fluid_parameters(config), borehole_ring_particles(specimen.packing),
                     shape.width, shape.height);
    FluidCoupling& fluid = sim.fluid();
    fluid.saturate_all();
    say(fmt::format("fluid on: {} domains, {} channels, scheme {}", fluid.network().domain_count(),
                    fluid.network().channels().size(),
                    fluid_scheme_name(fluid.parameters().solver.scheme)));

    Geometry geometry;
    const bool confined = confinement.steps > 0;
    geometry.length = confined ? sim.wall_length(WallSide::bottom) : shape.width;
    geometry.height = confined ? sim.wall_length(WallSide::left) : shape.height;
    geometry.thickness = config.rock.thickness;
    const auto& sides = config.fluid.boundaries;
    geometry.pressure_drop = sides[static_cast<std::size_t>(WallSide::left)].pressure -
                             sides[static_cast<std::size_t>(WallSide::right)].pressure;
    const double mu = config.fluid.fluid.viscosity;

    r.snapshots.push_back(take_snapshot(sim, "initial", fluid.time()));
    std::string csv = "phase,fluid_step,fluid_time_s,fluid_dt_s,q_in_m3_s,q_out_m3_s,"
                      "permeability_m2,fluid_balance_relative_error,stored_volume_m3\n";
    const SteadyPhase first = run_to_steady_state(sim, config.permeability, sim.time_step(),
                                                  geometry, "frozen", csv, options);
    const double k_frozen = permeability(0.5 * (first.flows.in + first.flows.out), mu, geometry);
    say(fmt::format("steady after {} fluid steps, {:.4g} s of fluid time: k = {:.4g} m^2",
                    first.steps, first.fluid_time, k_frozen));
    int stop_signal = first.stop_signal;
    if (!first.steady && stop_signal == 0)
        throw SimulationError(fmt::format(
            "permeability test: the flow is not steady after {} fluid steps (Q_in {:.4g}, Q_out "
            "{:.4g} m^3/s); raise permeability.max_fluid_steps or steady_tolerance",
            first.steps, first.flows.in, first.flows.out));

    SteadyPhase last = first;
    std::int64_t coupled = 0;
    bool settled = false;
    const PermeabilityConfig& perm = config.permeability;
    if (stop_signal == 0 && perm.settle_max_steps > 0) {
        const HealthLimits limits = platen_health_limits(sim);
        double peak_energy = 0.0;
        int checks = 0;
        while (coupled < perm.settle_max_steps && stop_signal == 0) {
            const std::int64_t burst =
                std::min<std::int64_t>(1000, perm.settle_max_steps - coupled);
            sim.run(burst);
            coupled += burst;
            ++checks;
            if (const auto diagnosis = check_numerical_health(sim, limits))
                throw SimulationError(diagnosis->message());
            const double energy = sim.kinetic_energy();
            peak_energy = std::max(peak_energy, energy);
            if (checks >= 5 && energy <= perm.settle_kinetic_fraction * peak_energy) {
                settled = true;
                break;
            }
            if (options.stop_signal)
                stop_signal = options.stop_signal();
        }
        say(fmt::format("{} coupled steps, kinetic energy {:.3g} J (peak {:.3g} J){}", coupled,
                        sim.kinetic_energy(), peak_energy, settled ? "" : ", not settled"));
        if (stop_signal == 0) {
            last =
                run_to_steady_state(sim, perm, sim.time_step(), geometry, "settled", csv, options);
            stop_signal = last.stop_signal;
        }
    }
    const double q = 0.5 * (last.flows.in + last.flows.out);
    const double k = permeability(q, mu, geometry);
    r.snapshots.push_back(take_snapshot(sim, "steady", fluid.time()));
    say(fmt::format("k = {:.4g} m^2 (Q_in {:.4g}, Q_out {:.4g} m^3/s)", k, last.flows.in,
                    last.flows.out));

    const FluidBalanceReport balance = fluid.balance_report();
    const double wall_seconds = seconds_since(start);
    auto& s = r.summary;
    s["scenario"] = scenario_name(config.scenario);
    s["title"] = config.title;
    s["hfdem_version"] = version_string;
    s["particles"] = sim.particles().size();
    s["bonds"] = sim.bonds().size();
    s["porosity"] = specimen.packing.porosity;
    s["domains"] = fluid.network().domain_count();
    s["channels"] = fluid.network().channels().size();
    s["permeability_m2"] = k;
    s["permeability_before_settling_m2"] = k_frozen;
    sim.fluid().evaluate_all_apertures(sim.particles(), sim.bonds(), sim.contacts());
    s["lattice_estimate_m2"] = lattice_estimate(fluid, sim.particles());
    s["q_in_m3_s"] = last.flows.in;
    s["q_out_m3_s"] = last.flows.out;
    s["flow_imbalance_relative"] = std::abs(last.flows.in - last.flows.out) / last.flows.in;
    s["steady"] = last.steady;
    s["time_to_steady_state_s"] = first.fluid_time;
    s["fluid_steps"] = first.steps + (coupled > 0 ? last.steps : 0);
    s["coupled_steps"] = coupled;
    s["skeleton_settled"] = settled;
    s["fluid_scheme"] = fluid_scheme_name(fluid.parameters().solver.scheme);
    s["fluid_linear_solver"] = fluid_linear_solver_name(fluid.parameters().solver.linear_solver);
    s["fluid_balance_relative_error"] = balance.relative_error;
    s["fluid_balance_residual_m3"] = balance.residual;
    s["inlet_pressure_mpa"] = sides[0].pressure / mpa;
    s["outlet_pressure_mpa"] = sides[1].pressure / mpa;
    s["flow_length_m"] = geometry.length;
    s["flow_height_m"] = geometry.height;
    s["viscosity_pa_s"] = mu;
    s["zero_load_aperture_m"] = config.fluid.channel.zero_load_aperture;
    s["closure_stress_mpa"] = config.fluid.channel.closure_stress / mpa;
    s["confinement_x_mpa"] = config.confinement.stress_x / mpa;
    s["confinement_y_mpa"] = config.confinement.stress_y / mpa;
    s["confinement_steps"] = confinement.steps;
    s["topology_changes"] = fluid.statistics().topology_changes;
    s["floor_hits"] = fluid.inventory().counters.floor_hits;
    s["steps"] = sim.step_count();
    s["time_step_s"] = sim.time_step();
    s["stable_time_step_s"] = specimen.stable_time_step;
    s["simulated_time_s"] = sim.time();
    s["fluid_time_s"] = fluid.time();
    s["wall_time_s"] = wall_seconds;
    s["threads"] = options.threads;
    s["interrupted"] = stop_signal != 0;
    s["stop_reason"] = stop_signal != 0 ? "interrupted" : (last.steady ? "steady" : "not steady");
    r.timeseries_csv = std::move(csv);
    r.cracks = sim.cracks();
    r.particles = sim.particles();
    r.bonds = sim.bonds();
    r.thickness = config.rock.thickness;
    r.stop_signal = stop_signal;
    return r;
}

} // namespace hfdem
