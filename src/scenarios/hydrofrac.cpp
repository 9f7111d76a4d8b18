#include "scenarios/hydrofrac.hpp"

#include "core/constants.hpp"
#include "core/error.hpp"
#include "core/stop_signal.hpp"
#include "core/wall_clock.hpp"
#include "hfdem/version.hpp"
#include "io/checkpoint.hpp"
#include "scenarios/confinement.hpp"
#include "scenarios/specimen_setup.hpp"
#include "simulation/numerical_guard.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <iostream>
#include <iterator>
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

} // namespace

ScenarioResult run_hydrofrac(const CaseConfig& config, const RunOptions& options) {
    if (options.resume)
        throw CheckpointError("the hydraulic fracturing test keeps no checkpoints yet: run it "
                              "again with --overwrite");
    const auto start = std::chrono::steady_clock::now();
    omp_set_num_threads(options.threads);
    Specimen specimen = build_specimen(config, confinement_walls(config));
    Simulation& sim = *specimen.simulation;
    const auto say = [&](const std::string& line) {
        if (!options.quiet)
            std::cerr << "[hydrofrac] " << line << "\n";
    };
    say(fmt::format("{} particles, {} bonds, dt = {:.3g} s", sim.particles().size(),
                    sim.bonds().size(), sim.time_step()));

    ScenarioResult r;
    const ConfinementOutcome confinement =
        confine_specimen(sim, config.confinement, options.stop_signal);
    int stop_signal = confinement.stop_signal;
    if (confinement.steps > 0)
        say(fmt::format("confined in {} steps (walls within {:.2g} % of their targets)",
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
    say(fmt::format("fluid on: {} domains, {} channels, scheme {}; V_b = {:.4g} m^3, R = {:.4g} "
                    "MPa/s, Q_in = {:.4g} m^3/s",
                    fluid.network().domain_count(), fluid.network().channels().size(),
                    fluid_scheme_name(fluid.parameters().solver.scheme), borehole_volume,
                    rate / mpa, q_in));

    const std::int64_t injection_step = sim.step_count();
    const double injection_time = sim.time();
    const std::size_t cracks_before = sim.cracks().size();
    r.snapshots.push_back(take_snapshot(sim, "before_injection", sim.time()));

    const HealthLimits limits = platen_health_limits(sim);
    std::string csv = "time_s,step,borehole_pressure_mpa,injected_volume_m3,"
                      "wall_left_stress_mpa,wall_right_stress_mpa,wall_bottom_stress_mpa,"
                      "wall_top_stress_mpa,cracks_tensile,cracks_shear,kinetic_energy_j,"
                      "fluid_stored_m3,fluid_outflow_m3,fluid_balance_relative_error\n";
    auto it = std::back_inserter(csv);
    const auto write_row = [&]() {
        const FluidBalanceReport b = fluid.balance_report();
        std::int64_t tensile = 0, shear = 0;
        for (const auto& c : sim.cracks())
            (c.mode == CrackMode::tensile ? tensile : shear)++;
        const auto stress = [&](WallSide side) {
            return walls ? sim.wall_stress(side) / mpa : 0.0;
        };
        fmt::format_to(it,
                       "{:.9g},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{},{},{:.6g},{:.9g},"
                       "{:.9g},{:.3g}\n",
                       sim.time(), sim.step_count(), fluid.borehole_pressure() / mpa, b.injected,
                       stress(WallSide::left), stress(WallSide::right), stress(WallSide::bottom),
                       stress(WallSide::top), tensile, shear, sim.kinetic_energy(), b.stored,
                       b.total_outflow, b.relative_error);
    };
    write_row();

    // The borehole pressure at the step each crack formed (the catalogue's cracks from
    // the confinement keep 0: the fluid was off).
    std::vector<double> crack_pressure(cracks_before, 0.0);
    double peak_pressure = fluid.borehole_pressure();
    double peak_time = sim.time();
    std::optional<double> initiation_pressure;
    std::optional<double> initiation_time;
    std::string stop_reason;
    const double edge_distance = config.packing.radius_max;
    const std::int64_t interval = config.output.interval_steps;
    auto last_progress = start;
    while (stop_reason.empty() && stop_signal == 0) {
        const std::int64_t next_sample = sim.step_count() + interval;
        while (sim.step_count() < next_sample) {
            sim.step();
            const double p = fluid.borehole_pressure();
            if (p > peak_pressure) {
                peak_pressure = p;
                peak_time = sim.time();
            }
            const auto& cracks = sim.cracks();
            for (std::size_t k = crack_pressure.size(); k < cracks.size(); ++k) {
                crack_pressure.push_back(p);
                if (!initiation_pressure) {
                    initiation_pressure = p;
                    initiation_time = sim.time();
                }
                if (config.injection.stop_at_edge && stop_reason.empty() &&
                    near_edge(cracks[k].position, shape.width, shape.height, edge_distance))
                    stop_reason = fmt::format("a crack reached within r_max of the specimen "
                                              "edge at step {}",
                                              sim.step_count());
            }
            if (options.stop_signal && sim.step_count() % signal_poll_steps == 0 &&
                (stop_signal = options.stop_signal()) != 0)
                break;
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
        const auto now = std::chrono::steady_clock::now();
        if (!options.quiet && now - last_progress > std::chrono::seconds(5)) {
            last_progress = now;
            say(fmt::format("step {} t {:.4g} ms P {:.3f} MPa (peak {:.3f}) cracks {}",
                            sim.step_count(), 1e3 * (sim.time() - injection_time), p / mpa,
                            peak_pressure / mpa, sim.cracks().size()));
        }
    }
    if (stop_signal != 0)
        stop_reason = fmt::format("interrupted by {} at step {}", stop_signal_name(stop_signal),
                                  sim.step_count());
    say(fmt::format("stopped: {}", stop_reason));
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
        initiation_pressure ? nlohmann::ordered_json(1e3 * first_crack_distance) : nullptr;
    s["breakdown_pressure_mpa"] = peak_pressure / mpa;
    s["breakdown_time_s"] = peak_time - injection_time;
    s["final_borehole_pressure_mpa"] = fluid.borehole_pressure() / mpa;
    s["cracks_before_injection"] = cracks_before;
    s["cracks_tensile"] = tensile;
    s["cracks_shear"] = shear;
    s["tensile_percent"] =
        total > 0 ? 100.0 * static_cast<double>(tensile) / static_cast<double>(total) : 0.0;
    s["crack_energy_tensile_j"] = energy_tensile;
    s["crack_energy_shear_j"] = energy_shear;
    s["total_crack_length_mm"] = 1e3 * length;
    s["fracture_azimuth_deg"] = azimuth ? nlohmann::ordered_json(*azimuth) : nullptr;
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
    for (std::size_t k = 0; k < r.cracks.size() && k < crack_pressure.size(); ++k)
        r.cracks[k].borehole_pressure = crack_pressure[k];
    r.particles = sim.particles();
    r.bonds = sim.bonds();
    r.thickness = config.rock.thickness;
    r.stop_signal = stop_signal;
    return r;
}

} // namespace hfdem
