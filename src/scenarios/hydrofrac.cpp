#include "scenarios/hydrofrac.hpp"

#include "analysis/fluid_front.hpp"
#include "analysis/kirsch_comparison.hpp"
#include "analysis/particle_stress.hpp"
#include "analysis/stress_map.hpp"
#include "core/constants.hpp"
#include "core/error.hpp"
#include "core/stop_signal.hpp"
#include "core/wall_clock.hpp"
#include "hfdem/version.hpp"
#include "io/checkpoint.hpp"
#include "io/progress_line.hpp"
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
#include <memory>
#include <numbers>
#include <omp.h>
#include <optional>
#include <string>
#include <vector>

namespace hfdem {

namespace {

// The stop request is looked at about this often (in steps); it never changes what is
// computed.
constexpr std::int64_t signal_poll_steps = 256;

bool near_edge(const Vec2& p, double width, double height, double distance) {
    return p.x < distance || p.y < distance || p.x > width - distance || p.y > height - distance;
}

// The principal axis of the covariance of the crack positions, degrees from +x in
// [0, 180); nullopt for fewer than two cracks.
std::optional<double> fracture_azimuth(const CrackCatalogue& cracks) {
    if (cracks.size() < 2)
        return std::nullopt;
    double mx = 0.0, my = 0.0;
    for (const auto& c : cracks) {
        mx += c.position.x;
        my += c.position.y;
    }
    const double n = static_cast<double>(cracks.size());
    mx /= n;
    my /= n;
    double sxx = 0.0, syy = 0.0, sxy = 0.0;
    for (const auto& c : cracks) {
        const double dx = c.position.x - mx, dy = c.position.y - my;
        sxx += dx * dx;
        syy += dy * dy;
        sxy += dx * dy;
    }
    double angle = 0.5 * std::atan2(2.0 * sxy, sxx - syy) * 180.0 / std::numbers::pi;
    if (angle < 0.0)
        angle += 180.0;
    if (angle >= 180.0)
        angle -= 180.0;
    return angle;
}

// The stress map (E22 of the E21 particle stresses) over the specimen's outline: grid
// points at multiples of `spacing` from (0, 0) to (width, height).
StressMap specimen_stress_map(const Simulation& sim, const SpecimenShape& shape, double spacing) {
    const auto stress = particle_stresses(sim);
    const Particles& p = sim.particles();
    MapGrid grid;
    grid.origin = {0.0, 0.0};
    grid.spacing = spacing;
    // The tolerance keeps a point on the far side when the outline is a multiple.
    grid.nx = static_cast<std::int32_t>(std::floor(shape.width / spacing + 1e-9)) + 1;
    grid.ny = static_cast<std::int32_t>(std::floor(shape.height / spacing + 1e-9)) + 1;
    return stress_map(p.position, p.radius, stress, grid);
}

// The engine as it was at `step`, replayed from a state saved at an earlier step (a
// seeded DEM is deterministic, for any thread count: the replay is bit-identical to the
// run). Used for the snapshots of moments that are known only after they have passed.
std::unique_ptr<Simulation> replay_to(const CaseConfig& config, const SimulationState& from,
                                      std::int64_t step) {
    auto sim = std::make_unique<Simulation>(Particles{}, Walls{}, mechanics_parameters(config));
    const FluidParameters fluid = fluid_parameters(config);
    sim->restore(from, &fluid);
    if (sim->step_count() > step)
        throw SimulationError(fmt::format("hydrofrac: cannot replay to step {} from a state "
                                          "at step {}",
                                          step, sim->step_count()));
    while (sim->step_count() < step)
        sim->step();
    return sim;
}

} // namespace

ScenarioResult run_hydrofrac(const CaseConfig& config, const RunOptions& options) {
    if (options.resume)
        throw CheckpointError("the hydraulic fracturing test keeps no checkpoints yet: run it "
                              "again with --overwrite");
    const auto start = std::chrono::steady_clock::now();
    omp_set_num_threads(options.threads);
    ProgressLine progress = ProgressLine::for_stderr("hydrofrac", options.quiet);
    Specimen specimen = build_specimen(config, confinement_walls(config));
    Simulation& sim = *specimen.simulation;
    progress.message(fmt::format("{} particles, {} bonds, dt = {:.3g} s", sim.particles().size(),
                                 sim.bonds().size(), sim.time_step()));

    ScenarioResult r;
    const ConfinementOutcome confinement =
        confine_specimen(sim, config.confinement,
                         confinement_progress_hook(progress, sim, start, options.stop_signal));
    int stop_signal = confinement.stop_signal;
    if (confinement.steps > 0)
        progress.message(fmt::format("confined in {} steps (walls within {:.2g} % of their "
                                     "targets)",
                                     confinement.steps, 100.0 * confinement.worst_relative_error));
    const bool walls = confinement_walls(config)[0];

    // The fluid comes on after the confinement (spec section 6).
    const SpecimenShape& shape = config.packing.shape;
    sim.enable_fluid(fluid_parameters(config), borehole_ring_particles(specimen.packing),
                     shape.width, shape.height);
    FluidCoupling& fluid = sim.fluid();
    const std::int32_t borehole = fluid.borehole_domain();
    if (borehole < 0)
        throw SimulationError("hydrofrac: the specimen has no borehole domain (is "
                              "specimen.borehole_diameter_mm > 0?)");
    const double borehole_volume =
        fluid.inventory().apparent_volume[static_cast<std::size_t>(borehole)];
    const double rate = config.injection.pressurizing_rate;
    const double q_in = rate * borehole_volume / config.fluid.fluid.bulk_modulus;
    fluid.set_injection_rate(q_in);
    progress.message(fmt::format("fluid on: {} domains, {} channels, scheme {}; V_b = {:.4g} "
                                 "m^3, R = {:.4g} MPa/s, Q_in = {:.4g} m^3/s",
                                 fluid.network().domain_count(), fluid.network().channels().size(),
                                 fluid_scheme_name(fluid.parameters().solver.scheme),
                                 borehole_volume, rate / mpa, q_in));

    const std::int64_t injection_step = sim.step_count();
    const double injection_time = sim.time();
    const std::size_t cracks_before = sim.cracks().size();
    const double thickness = config.rock.thickness;
    const double map_spacing = config.output.stress_map_spacing;
    r.snapshots.push_back(take_snapshot(sim, "before_injection", sim.time()));
    r.stress_maps.push_back(
        {"stress_map_before_injection.csv", specimen_stress_map(sim, shape, map_spacing)});
    // Kirsch's hole under the confining stresses, compared at 2, 3 and 4 hole radii
    // (analysis/kirsch_comparison.hpp, docs/stress-maps.md).
    const KirschProblem kirsch{shape.centre(), 0.5 * shape.borehole_diameter,
                               config.confinement.stress_x, config.confinement.stress_y};
    const KirschComparison kirsch_before = compare_with_kirsch(r.stress_maps.back().map, kirsch);
    const double saturated_area_before = saturated_area(fluid.inventory(), thickness, borehole);

    const HealthLimits limits = platen_health_limits(sim);
    std::string csv = "time_s,step,borehole_pressure_mpa,injected_volume_m3,"
                      "wall_left_stress_mpa,wall_right_stress_mpa,wall_bottom_stress_mpa,"
                      "wall_top_stress_mpa,cracks_tensile,cracks_shear,kinetic_energy_j,"
                      "fluid_stored_m3,fluid_outflow_m3,fluid_balance_relative_error\n";
    auto it = std::back_inserter(csv);
    std::int64_t count_tensile = 0, count_shear = 0;
    for (const auto& c : sim.cracks())
        (c.mode == CrackMode::tensile ? count_tensile : count_shear)++;
    const auto write_row = [&]() {
        const FluidBalanceReport b = fluid.balance_report();
        const auto stress = [&](WallSide side) {
            return walls ? sim.wall_stress(side) / mpa : 0.0;
        };
        fmt::format_to(it,
                       "{:.9g},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{},{},{:.6g},{:.9g},"
                       "{:.9g},{:.3g}\n",
                       sim.time(), sim.step_count(), fluid.borehole_pressure() / mpa, b.injected,
                       stress(WallSide::left), stress(WallSide::right), stress(WallSide::bottom),
                       stress(WallSide::top), count_tensile, count_shear, sim.kinetic_energy(),
                       b.stored, b.total_outflow, b.relative_error);
    };
    write_row();

    // The moments of the report. The state at the start of each output interval is kept
    // (one copy per interval), so that a moment found during the interval (the first
    // crack) or only afterwards (the peak) can be replayed exactly to its step.
    SimulationState interval_state = sim.state();
    SimulationState peak_state = interval_state;
    double peak_pressure = fluid.borehole_pressure();
    double peak_time = sim.time();
    std::int64_t peak_step = sim.step_count();
    bool peak_in_interval = false;
    std::optional<double> initiation_pressure, initiation_time, initiation_saturated_area;
    std::optional<std::int64_t> initiation_step;
    // The fluid front (docs/hydrofrac.md): the first step at which the borehole's
    // saturated cluster contains a domain with a channel to a specimen side.
    SaturatedCluster cluster;
    std::optional<std::int64_t> boundary_step;
    double boundary_time = 0.0, boundary_pressure = 0.0;
    CrackOpening boundary_opening;
    std::string stop_reason;
    const double edge_distance = config.packing.radius_max;
    const std::int64_t interval = config.output.interval_steps;
    const std::int64_t snapshot_interval = config.output.snapshot_interval_steps;
    const auto report_progress = [&]() {
        const double wall = seconds_since(start);
        if (!progress.due(wall))
            return;
        ProgressStatus st;
        st.phase = "injection";
        st.step = sim.step_count();
        st.time = sim.time() - injection_time;
        st.borehole_pressure = fluid.borehole_pressure();
        st.peak_pressure = peak_pressure;
        st.cracks_tensile = count_tensile;
        st.cracks_shear = count_shear;
        if (config.injection.max_time > 0.0) {
            // The other criteria may stop the run earlier: a bound.
            st.remaining_steps = (config.injection.max_time - st.time) / sim.time_step();
            st.eta_is_bound = true;
        }
        progress.update(st, wall);
    };
    while (stop_reason.empty() && stop_signal == 0) {
        const std::int64_t next_sample = sim.step_count() + interval;
        while (sim.step_count() < next_sample) {
            sim.step();
            const double p = fluid.borehole_pressure();
            if (p > peak_pressure) {
                peak_pressure = p;
                peak_time = sim.time();
                peak_step = sim.step_count();
                peak_in_interval = true;
            }
            const auto& cracks = sim.cracks();
            const std::size_t new_from = static_cast<std::size_t>(count_tensile + count_shear);
            for (std::size_t k = new_from; k < cracks.size(); ++k) {
                (cracks[k].mode == CrackMode::tensile ? count_tensile : count_shear)++;
                if (config.injection.stop_at_edge && stop_reason.empty() &&
                    near_edge(cracks[k].position, shape.width, shape.height, edge_distance))
                    stop_reason = fmt::format("a crack reached within r_max of the specimen "
                                              "edge at step {}",
                                              sim.step_count());
            }
            if (!initiation_step && cracks.size() > cracks_before) {
                // The catalogue's step and time: those at the start of the step in which
                // the bond broke (the pressure is the one of that step's fluid stage).
                initiation_step = cracks[cracks_before].step;
                initiation_pressure = cracks[cracks_before].borehole_pressure;
                initiation_time = cracks[cracks_before].time;
                initiation_saturated_area = saturated_area(fluid.inventory(), thickness, borehole);
                // The state of the step before, replayed from the interval's start.
                const auto before = replay_to(config, interval_state, *initiation_step);
                r.snapshots.push_back(take_snapshot(*before, "before_initiation", before->time()));
                r.stress_maps.push_back({"stress_map_before_initiation.csv",
                                         specimen_stress_map(*before, shape, map_spacing)});
            }
            if (!boundary_step &&
                cluster.reaches_boundary(fluid.network(), fluid.inventory(), borehole)) {
                boundary_step = sim.step_count();
                boundary_time = sim.time();
                boundary_pressure = p;
                // The wet-region step keeps only its channels' apertures current.
                fluid.evaluate_all_apertures(sim.particles(), sim.bonds(), sim.contacts());
                boundary_opening = crack_opening(sim.particles(), sim.bonds(), &fluid);
            }
            if (snapshot_interval > 0 &&
                (sim.step_count() - injection_step) % snapshot_interval == 0)
                r.snapshots.push_back(take_snapshot(
                    sim, fmt::format("injection_step_{:010}", sim.step_count() - injection_step),
                    sim.time()));
            if (sim.step_count() % signal_poll_steps == 0) {
                report_progress();
                if (options.stop_signal && (stop_signal = options.stop_signal()) != 0)
                    break;
            }
        }
        if (const auto diagnosis = check_numerical_health(sim, limits))
            throw SimulationError(diagnosis->message());
        write_row();
        const double p = fluid.borehole_pressure();
        if (stop_reason.empty() && peak_time < sim.time() &&
            p < config.injection.stop_pressure_fraction * peak_pressure && peak_pressure > 0.0)
            stop_reason = fmt::format("the borehole pressure fell below {} x its peak",
                                      config.injection.stop_pressure_fraction);
        if (stop_reason.empty() && config.injection.max_time > 0.0 &&
            sim.time() - injection_time >= config.injection.max_time)
            stop_reason = "injection.max_time_s reached";
        // The next interval starts here.
        if (peak_in_interval)
            std::swap(peak_state, interval_state);
        peak_in_interval = false;
        interval_state = sim.state();
    }
    if (stop_signal != 0)
        stop_reason = fmt::format("interrupted by {} at step {}", stop_signal_name(stop_signal),
                                  sim.step_count());
    progress.message(fmt::format("stopped: {}", stop_reason));
    // The breakdown: the state at the peak, replayed (the peak is known only now).
    if (peak_step == sim.step_count()) {
        r.snapshots.push_back(take_snapshot(sim, "breakdown", sim.time()));
    } else {
        // Every interval has ended (also an interrupted one): peak_state is the start of
        // the interval of the peak.
        const auto at_peak = replay_to(config, peak_state, peak_step);
        r.snapshots.push_back(take_snapshot(*at_peak, "breakdown", at_peak->time()));
    }
    r.snapshots.push_back(take_snapshot(sim, "final", sim.time()));

    const FluidBalanceReport balance = fluid.balance_report();
    std::int64_t tensile = 0, shear = 0;
    double energy_tensile = 0.0, energy_shear = 0.0, length = 0.0;
    for (const auto& c : sim.cracks()) {
        if (c.mode == CrackMode::tensile) {
            ++tensile;
            energy_tensile += c.energy;
        } else {
            ++shear;
            energy_shear += c.energy;
        }
        length += c.length;
    }
    const std::int64_t total = tensile + shear;
    const auto azimuth = fracture_azimuth(sim.cracks());
    const Vec2 centre = shape.centre();
    double first_crack_distance = 0.0;
    if (sim.cracks().size() > cracks_before) {
        const Vec2 d = sim.cracks()[cracks_before].position - centre;
        first_crack_distance = std::sqrt(d.x * d.x + d.y * d.y);
    }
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
    s["confinement_x_mpa"] = config.confinement.stress_x / mpa;
    s["confinement_y_mpa"] = config.confinement.stress_y / mpa;
    s["confinement_steps"] = confinement.steps;
    s["pressurizing_rate_mpa_s"] = rate / mpa;
    s["borehole_volume_m3"] = borehole_volume;
    s["injection_rate_m3_s"] = q_in;
    s["injection_start_step"] = injection_step;
    s["injection_start_time_s"] = injection_time;
    s["crack_initiation_pressure_mpa"] =
        initiation_pressure ? nlohmann::ordered_json(*initiation_pressure / mpa) : nullptr;
    s["crack_initiation_time_s"] =
        initiation_time ? nlohmann::ordered_json(*initiation_time - injection_time) : nullptr;
    s["first_crack_distance_from_centre_mm"] =
        initiation_pressure ? nlohmann::ordered_json(first_crack_distance / mm) : nullptr;
    s["crack_initiation_step"] =
        initiation_step ? nlohmann::ordered_json(*initiation_step) : nullptr;
    s["breakdown_pressure_mpa"] = peak_pressure / mpa;
    s["breakdown_step"] = peak_step;
    s["breakdown_time_s"] = peak_time - injection_time;
    s["final_borehole_pressure_mpa"] = fluid.borehole_pressure() / mpa;
    s["cracks_before_injection"] = cracks_before;
    s["cracks_tensile"] = tensile;
    s["cracks_shear"] = shear;
    s["tensile_percent"] =
        total > 0 ? 100.0 * static_cast<double>(tensile) / static_cast<double>(total) : 0.0;
    s["crack_energy_tensile_j"] = energy_tensile;
    s["crack_energy_shear_j"] = energy_shear;
    s["total_crack_length_mm"] = length / mm;
    s["fracture_azimuth_deg"] = azimuth ? nlohmann::ordered_json(*azimuth) : nullptr;
    // Spec section 10: the fluid front and the crack aperture when it reaches the outline.
    s["fluid_at_boundary_step"] = boundary_step ? nlohmann::ordered_json(*boundary_step) : nullptr;
    s["fluid_at_boundary_time_s"] =
        boundary_step ? nlohmann::ordered_json(boundary_time - injection_time) : nullptr;
    s["fluid_at_boundary_borehole_pressure_mpa"] =
        boundary_step ? nlohmann::ordered_json(boundary_pressure / mpa) : nullptr;
    s["broken_pairs_at_boundary"] =
        boundary_step ? nlohmann::ordered_json(boundary_opening.broken_pairs) : nullptr;
    s["mean_crack_aperture_at_boundary_mm"] =
        boundary_step && boundary_opening.broken_pairs > 0
            ? nlohmann::ordered_json(boundary_opening.mean_opening / mm)
            : nullptr;
    s["mean_crack_channel_aperture_at_boundary_mm"] =
        boundary_step && boundary_opening.channels > 0
            ? nlohmann::ordered_json(boundary_opening.mean_channel_aperture / mm)
            : nullptr;
    s["saturated_area_before_injection_mm2"] = saturated_area_before / (mm * mm);
    s["saturated_area_at_initiation_mm2"] =
        initiation_saturated_area ? nlohmann::ordered_json(*initiation_saturated_area / (mm * mm))
                                  : nullptr;
    s["kirsch_rms_error_mpa"] = std::isfinite(kirsch_before.rms_error)
                                    ? nlohmann::ordered_json(kirsch_before.rms_error / mpa)
                                    : nullptr;
    s["kirsch_values"] = kirsch_before.values;
    s["stress_map_spacing_mm"] = map_spacing / mm;
    auto& snapshots = s["snapshots"] = nlohmann::ordered_json::array();
    for (const Snapshot& snap : r.snapshots)
        snapshots.push_back({{"label", snap.label}, {"step", snap.step}, {"time_s", snap.time}});
    s["injected_volume_m3"] = balance.injected;
    s["fluid_stored_change_m3"] = balance.stored_change;
    s["fluid_outflow_m3"] = balance.total_outflow;
    s["fluid_balance_relative_error"] = balance.relative_error;
    s["fluid_balance_residual_m3"] = balance.residual;
    s["fluid_scheme"] = fluid_scheme_name(fluid.parameters().solver.scheme);
    s["viscosity_pa_s"] = config.fluid.fluid.viscosity;
    s["steps"] = sim.step_count();
    s["time_step_s"] = sim.time_step();
    s["stable_time_step_s"] = specimen.stable_time_step;
    s["simulated_time_s"] = sim.time();
    s["wall_time_s"] = wall_seconds;
    s["threads"] = options.threads;
    s["interrupted"] = stop_signal != 0;
    s["stop_reason"] = stop_reason;
    r.timeseries_csv = std::move(csv);
    r.cracks = sim.cracks();
    r.particles = sim.particles();
    r.bonds = sim.bonds();
    r.thickness = config.rock.thickness;
    r.stop_signal = stop_signal;
    return r;
}

} // namespace hfdem
