#include "scenarios/hydrofrac.hpp"

#include "analysis/kirsch_comparison.hpp"
#include "analysis/particle_stress.hpp"
#include "analysis/stress_map.hpp"
#include "core/constants.hpp"
#include "core/error.hpp"
#include "core/stop_signal.hpp"
#include "io/atomic_file.hpp"
#include "io/table_writers.hpp"
#include "scenarios/hydrofrac_report.hpp"
#include "scenarios/run_session.hpp"
#include "scenarios/snapshot.hpp"
#include "scenarios/specimen_setup.hpp"

#include <cmath>
#include <fmt/format.h>
#include <iostream>
#include <memory>
#include <string>
#include <utility>

namespace hfdem {

namespace {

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

// The files a run makes as it goes, into the output directory (none without one).
struct RunFiles {
    const CaseConfig& config;
    const RunOptions& options;
    HydrofracRecorder& rec;

    void snapshot(const Simulation& sim, std::string label) const {
        rec.snapshots.push_back(write_snapshot_files(
            options.output_dir, take_snapshot(sim, std::move(label), sim.time()),
            options.vtk_encoding));
    }
    // The stress map of `sim` in stress_map_MOMENT.csv.
    StressMap stress_map(const Simulation& sim, const std::string& moment) const {
        StressMap map =
            specimen_stress_map(sim, config.packing.shape, config.output.stress_map_spacing);
        if (!options.output_dir.empty())
            write_file_atomically(options.output_dir / ("stress_map_" + moment + ".csv"),
                                  stress_map_csv(map));
        return map;
    }
};

// A row of the time series; `counts` are up to date.
HydrofracSample take_sample(const Simulation& sim, bool walls, const CrackCounts& counts) {
    const FluidCoupling& fluid = sim.fluid();
    const FluidBalanceReport b = fluid.balance_report();
    HydrofracSample s{sim.step_count(), sim.time(), fluid.borehole_pressure(), b.injected};
    for (WallSide side : all_wall_sides)
        s.wall_stress[static_cast<std::size_t>(side)] = walls ? sim.wall_stress(side) : 0.0;
    s.cracks_tensile = counts.tensile;
    s.cracks_shear = counts.shear;
    s.kinetic_energy = sim.kinetic_energy();
    s.fluid_stored = b.stored;
    s.fluid_outflow = b.total_outflow;
    s.balance_relative_error = b.relative_error;
    return s;
}

// A new run: the specimen packed and bonded in its walls, the confinement started.
std::unique_ptr<Simulation> start_hydrofrac(const CaseConfig& config, HydrofracRecorder& rec,
                                            RunSession& session) {
    Specimen specimen = build_specimen(config, confinement_walls(config));
    Simulation& sim = *specimen.simulation;
    session.progress().message(fmt::format("{} particles, {} bonds, dt = {:.3g} s",
                                           sim.particles().size(), sim.bonds().size(),
                                           sim.time_step()));
    rec.porosity = specimen.packing.porosity;
    rec.stable_time_step = specimen.stable_time_step;
    rec.borehole_ring = borehole_ring_particles(specimen.packing);
    rec.confinement = start_confinement(sim, config.confinement);
    return std::move(specimen.simulation);
}

// The fluid on (spec section 6) and the borehole pumped at Q_in = R V_b / K_f: the
// moment before injection (snapshot, stress map, Kirsch), the first sample, the
// detectors started.
void start_injection(Simulation& sim, const CaseConfig& config, HydrofracRecorder& rec,
                     const RunFiles& files, RunSession& session) {
    const SpecimenShape& shape = config.packing.shape;
    sim.enable_fluid(fluid_parameters(config), rec.borehole_ring, shape.width, shape.height);
    FluidCoupling& fluid = sim.fluid();
    const std::int32_t borehole = fluid.borehole_domain();
    if (borehole < 0)
        throw SimulationError("hydrofrac: the specimen has no borehole domain (is "
                              "specimen.borehole_diameter_mm > 0?)");
    rec.borehole_volume = fluid.inventory().apparent_volume[static_cast<std::size_t>(borehole)];
    const double rate = config.injection.pressurizing_rate;
    rec.injection_rate = rate * rec.borehole_volume / config.fluid.fluid.bulk_modulus;
    fluid.set_injection_rate(rec.injection_rate);
    session.progress().message(fmt::format(
        "fluid on: {} domains, {} channels, scheme {}; V_b = {:.4g} m^3, R = {:.4g} MPa/s, Q_in "
        "= {:.4g} m^3/s",
        fluid.network().domain_count(), fluid.network().channels().size(),
        fluid_scheme_name(fluid.parameters().solver.scheme), rec.borehole_volume, rate / mpa,
        rec.injection_rate));

    rec.injection_step = sim.step_count();
    rec.injection_time = sim.time();
    rec.cracks_before = static_cast<std::int64_t>(sim.cracks().size());
    files.snapshot(sim, "before_injection");
    // Kirsch's hole under the confining stresses, compared at 2, 3 and 4 hole radii
    // (analysis/kirsch_comparison.hpp, docs/stress-maps.md).
    const KirschProblem kirsch{shape.centre(), 0.5 * shape.borehole_diameter,
                               config.confinement.stress_x, config.confinement.stress_y};
    const KirschComparison before =
        compare_with_kirsch(files.stress_map(sim, "before_injection"), kirsch);
    rec.kirsch_rms_error = before.rms_error;
    rec.kirsch_values = before.values;
    rec.saturated_area_before = saturated_area(fluid.inventory(), config.rock.thickness, borehole);

    rec.counts.observe(sim.cracks());
    rec.samples.push_back(take_sample(sim, confinement_walls(config)[0], rec.counts));
    rec.first_crack.catalogue_start = sim.cracks().size();
    rec.edge = {shape.width, shape.height, config.packing.radius_max, sim.cracks().size(), {}};
    rec.peak = PeakTracker::starting_at(fluid.borehole_pressure(), sim.step_count(), sim.time());
    rec.interval_state = sim.state();
    rec.peak_state = rec.interval_state;
    rec.phase = HydrofracPhase::injection;
}

// The detectors, after every step of the injection (docs/hydrofrac.md).
void observe_injection_step(Simulation& sim, const CaseConfig& config, HydrofracRecorder& rec,
                            const RunFiles& files) {
    FluidCoupling& fluid = sim.fluid();
    const double p = fluid.borehole_pressure();
    if (rec.peak.observe(p, sim.step_count(), sim.time()))
        rec.peak_in_interval = true;
    const CrackCatalogue& cracks = sim.cracks();
    rec.counts.observe(cracks);
    rec.edge.observe(cracks);
    const std::int32_t borehole = fluid.borehole_domain();
    if (rec.first_crack.observe(cracks)) {
        rec.initiation_saturated_area =
            saturated_area(fluid.inventory(), config.rock.thickness, borehole);
        rec.initiation_opening = crack_opening(sim.particles(), sim.bonds(), nullptr);
        // The state of the step before the first crack, replayed from the interval's start.
        const auto before =
            replay_to(config, rec.interval_state, cracks[*rec.first_crack.index].step);
        files.snapshot(*before, "before_initiation");
        files.stress_map(*before, "before_initiation");
    }
    // Every step: the saturation states only, which need no synchronised volumes.
    if (rec.fluid_front.observe(fluid.network_unsynchronised(), fluid.inventory_unsynchronised(),
                                borehole, sim.step_count(), sim.time(), p)) {
        // The wet-region step keeps only its channels' apertures current.
        fluid.evaluate_all_apertures(sim.particles(), sim.bonds(), sim.contacts());
        rec.boundary_opening = crack_opening(sim.particles(), sim.bonds(), &fluid);
        rec.boundary_saturated_area =
            saturated_area(fluid.inventory(), config.rock.thickness, borehole);
    }
}

// The first of the case's stop criteria that holds now, at the end of an output interval
// (docs/hydrofrac.md, "When a run ends"); "" when none does.
std::string stop_criterion_met(const Simulation& sim, const CaseConfig& config,
                               const HydrofracRecorder& rec) {
    const InjectionConfig& injection = config.injection;
    const double injected_for = sim.time() - rec.injection_time;
    if (injection.stop_at_edge && rec.edge.index)
        return fmt::format("a crack reached within r_max of the specimen edge at step {}",
                           sim.cracks()[*rec.edge.index].step + 1);
    const FluidAtBoundary& front = rec.fluid_front;
    if (injection.stop_at_fluid_boundary && front.step &&
        injected_for >= (1.0 + injection.fluid_boundary_margin) * (front.time - rec.injection_time))
        return fmt::format("the fluid reached the boundary at step {}, and the margin of {} x the "
                           "injection time to it has passed",
                           *front.step, injection.fluid_boundary_margin);
    if (injection.stop_pressure_fraction > 0.0 &&
        fell_below_peak(rec.peak, sim.fluid().borehole_pressure(), sim.time(),
                        injection.stop_pressure_fraction))
        return fmt::format("the borehole pressure fell below {} x its peak",
                           injection.stop_pressure_fraction);
    if (injection.max_time > 0.0 && injected_for >= injection.max_time)
        return "injection.max_time_s reached";
    return {};
}

// The end of an output interval: the health check, the sample, the stop criteria, the
// states kept for the replays, and a periodic checkpoint when one is due.
void end_interval(Simulation& sim, const CaseConfig& config, HydrofracRecorder& rec,
                  RunSession& session, RunLoop& loop) {
    session.check_health(sim);
    rec.samples.push_back(take_sample(sim, confinement_walls(config)[0], rec.counts));
    rec.stop_reason = stop_criterion_met(sim, config, rec);
    if (rec.peak_in_interval)
        std::swap(rec.peak_state, rec.interval_state);
    rec.peak_in_interval = false;
    rec.interval_state = sim.state();
    if (!rec.stop_reason.empty())
        loop.stop(rec.stop_reason);
    else if (session.checkpoint_due(sim.step_count()))
        session.write_checkpoint(sim, hydrofrac_section(rec, sim.step_count()));
}

ProgressStatus injection_progress(const Simulation& sim, const CaseConfig& config,
                                  const HydrofracRecorder& rec) {
    ProgressStatus st;
    st.phase = "injection";
    st.step = sim.step_count();
    st.time = sim.time() - rec.injection_time;
    st.borehole_pressure = sim.fluid().borehole_pressure();
    st.peak_pressure = rec.peak.value;
    st.cracks_tensile = rec.counts.tensile;
    st.cracks_shear = rec.counts.shear;
    if (config.injection.max_time > 0.0) {
        // The other criteria may stop the run earlier: a bound.
        st.remaining_steps = (config.injection.max_time - st.time) / sim.time_step();
        st.eta_is_bound = true;
    }
    return st;
}

// The injection phase on the run loop: the detectors every step, the scheduled
// snapshots, a sample every output interval.
LoopOutcome inject(Simulation& sim, const CaseConfig& config, HydrofracRecorder& rec,
                   const RunFiles& files, RunSession& session) {
    RunLoop loop([&] { sim.step(); }, [&] { return sim.step_count(); });
    loop.observe([&] { observe_injection_step(sim, config, rec, files); });
    loop.after_step(every_steps(config.output.snapshot_interval_steps, rec.injection_step), [&] {
        files.snapshot(sim,
                       fmt::format("injection_step_{:010}", sim.step_count() - rec.injection_step));
    });
    loop.after_step(every_steps(config.output.interval_steps, rec.injection_step),
                    [&] { end_interval(sim, config, rec, session, loop); });
    session.poll_stop_request(loop, [&](double wall) {
        session.progress().update(injection_progress(sim, config, rec), wall);
    });
    return loop.run();
}

} // namespace

ScenarioResult run_hydrofrac(const CaseConfig& config, const RunOptions& options) {
    RunSession session(config, options, "hydrofrac");
    std::unique_ptr<Simulation> owned;
    HydrofracRecorder rec;
    if (session.resuming())
        rec = read_hydrofrac_section(session.read_checkpoint(owned),
                                     options.checkpoint_file.string());
    else
        owned = start_hydrofrac(config, rec, session);
    Simulation& sim = *owned;
    if (rec.phase == HydrofracPhase::finished) {
        // A finished run resumed: the stop criteria are outside the case's fingerprint, and
        // one whose criteria no longer hold (a later max_time_s, the edge stop off)
        // continues from its last interval's end as if it had never stopped.
        const std::string ended = rec.stop_reason;
        rec.stop_reason = stop_criterion_met(sim, config, rec);
        if (rec.stop_reason.empty()) {
            rec.phase = HydrofracPhase::injection;
            // Said even when quiet, like the resume itself: a log shows that the run went on.
            std::cerr << fmt::format("[hydrofrac] the run had ended ({}), but none of the case's "
                                     "stop criteria holds now: it continues\n",
                                     ended);
        }
    }
    session.set_health_limits(platen_health_limits(sim));
    const RunFiles files{config, options, rec};
    const auto checkpoint_now = [&] {
        session.write_checkpoint(sim, hydrofrac_section(rec, sim.step_count()));
    };
    RunEnd end;
    end.threads = options.threads;
    const auto interrupted = [&](const LoopOutcome& outcome) {
        end.stop_signal = outcome.stop_signal;
        end.stop_reason = fmt::format("interrupted by {} at step {}",
                                      stop_signal_name(outcome.stop_signal), sim.step_count());
        checkpoint_now();
        session.progress().message(fmt::format("stopped: {}", end.stop_reason));
    };

    if (rec.phase == HydrofracPhase::confinement) {
        const LoopOutcome outcome = run_confinement_phase(
            sim, config.confinement, config.output.interval_steps, rec.confinement, session,
            [&] { return hydrofrac_section(rec, sim.step_count()); });
        if (outcome.interrupted()) {
            interrupted(outcome);
            return confinement_partial_result(config, sim, rec, end);
        }
        start_injection(sim, config, rec, files, session);
    }
    if (rec.phase == HydrofracPhase::injection) {
        const LoopOutcome outcome = inject(sim, config, rec, files, session);
        if (!outcome.interrupted())
            rec.phase = HydrofracPhase::finished;
        else
            interrupted(outcome);
    }
    if (rec.phase == HydrofracPhase::finished) {
        end.stop_reason = rec.stop_reason;
        checkpoint_now(); // the finished run: --resume reports it again
        session.progress().message(fmt::format("stopped: {}", end.stop_reason));
    }

    // The breakdown: the state at the peak, replayed (the peak is known only now) from
    // the start of its output interval; and the final state. Not part of the checkpoint:
    // a resumed run takes them again at its end.
    HydrofracRecorder report = std::move(rec);
    const RunFiles report_files{config, options, report};
    // The peak's row joins the time series: the samples are an output interval apart, and
    // the pressure curve should go through the breakdown the summary reports.
    const bool walls = confinement_walls(config)[0];
    FractureMoment breakdown;
    if (report.peak.step == sim.step_count()) {
        report_files.snapshot(sim, "breakdown");
        breakdown = fracture_moment_now(sim, config.rock.thickness);
        add_sample_in_step_order(report.samples, take_sample(sim, walls, report.counts));
    } else {
        const auto at_peak =
            replay_to(config, report.peak_in_interval ? report.interval_state : report.peak_state,
                      report.peak.step);
        report_files.snapshot(*at_peak, "breakdown");
        breakdown = fracture_moment_now(*at_peak, config.rock.thickness);
        CrackCounts counts_at_peak;
        counts_at_peak.observe(at_peak->cracks());
        add_sample_in_step_order(report.samples, take_sample(*at_peak, walls, counts_at_peak));
    }
    report_files.snapshot(sim, "final");
    end.wall_seconds = session.total_wall_seconds();
    return hydrofrac_result(config, sim, report, breakdown, end);
}

} // namespace hfdem
