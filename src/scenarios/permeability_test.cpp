#include "scenarios/permeability_test.hpp"

#include "core/constants.hpp"
#include "core/error.hpp"
#include "core/stop_signal.hpp"
#include "io/summary.hpp"
#include "scenarios/permeability_recorder.hpp"
#include "scenarios/run_session.hpp"
#include "scenarios/snapshot.hpp"
#include "scenarios/specimen_setup.hpp"
#include "scenarios/summary_keys.hpp"

#include <cmath>
#include <fmt/format.h>
#include <iterator>
#include <memory>

namespace hfdem {

namespace {

// E26 for a flow Q across the specimen.
double permeability(double flow, double viscosity, const FlowGeometry& g) {
    return flow * viscosity * g.length / (g.height * g.thickness * g.pressure_drop);
}

const char* phase_label(PermeabilityPhase phase) {
    return phase == PermeabilityPhase::frozen ? "frozen" : "settled";
}

std::string timeseries_csv(const std::vector<PermeabilitySample>& samples) {
    std::string csv = "phase,fluid_step,fluid_time_s,fluid_dt_s,q_in_m3_s,q_out_m3_s,"
                      "permeability_m2,fluid_balance_relative_error,stored_volume_m3\n";
    auto it = std::back_inserter(csv);
    for (const PermeabilitySample& s : samples)
        fmt::format_to(it, "{},{},{:.9g},{:.6g},{:.9g},{:.9g},{:.9g},{:.6g},{:.9g}\n",
                       phase_label(s.phase), s.fluid_step, s.fluid_time, s.fluid_dt, s.inflow,
                       s.outflow, s.permeability, s.balance_relative_error, s.stored_volume);
    return csv;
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

// The test's phases after one another, each on the run loop; the recorder says where
// the test is, so that a stopped test continues in the phase it was in.
class PermeabilityRun {
  public:
    PermeabilityRun(const CaseConfig& config, const RunOptions& options, RunSession& session,
                    Simulation& sim, PermeabilityRecorder& rec)
        : config_(config), perm_(config.permeability), options_(options), session_(session),
          sim_(sim), rec_(rec) {}

    void checkpoint() { session_.write_checkpoint(sim_, permeability_section(rec_)); }
    void say(const std::string& line) { session_.progress().message(line); }
    void snapshot(std::string label) {
        rec_.snapshots.push_back(write_snapshot_files(
            options_.output_dir, take_snapshot(sim_, std::move(label), sim_.fluid().time()),
            options_.vtk_encoding));
    }

    // Phase 0 (spec section 6): the servo walls to the confining stresses, if any.
    LoopOutcome confine() {
        return run_confinement_phase(sim_, config_.confinement, config_.output.interval_steps,
                                     rec_.confinement, session_,
                                     [&] { return permeability_section(rec_); });
    }

    // The fluid on, every domain saturated at 0 Pa, E26's geometry (the walls' lengths
    // when confined), phase 1 ready.
    void start_flow() {
        const SpecimenShape& shape = config_.packing.shape;
        sim_.enable_fluid(fluid_parameters(config_), rec_.borehole_ring, shape.width, shape.height);
        FluidCoupling& fluid = sim_.fluid();
        fluid.saturate_all();
        say(fmt::format("fluid on: {} domains, {} channels, scheme {}",
                        fluid.network().domain_count(), fluid.network().channels().size(),
                        fluid_scheme_name(fluid.parameters().solver.scheme)));
        const bool confined = rec_.confinement.steps > 0;
        FlowGeometry& g = rec_.geometry;
        g.length = confined ? sim_.wall_length(WallSide::bottom) : shape.width;
        g.height = confined ? sim_.wall_length(WallSide::left) : shape.height;
        g.thickness = config_.rock.thickness;
        const auto& sides = config_.fluid.boundaries;
        g.pressure_drop = sides[static_cast<std::size_t>(WallSide::left)].pressure -
                          sides[static_cast<std::size_t>(WallSide::right)].pressure;
        snapshot("initial");
        rec_.frozen = start_steady_phase();
        rec_.phase = PermeabilityPhase::frozen;
    }

    // A steady-state phase (1 or 3): fluid-only implicit steps from the mechanical step,
    // growing geometrically, until the inflow equals the outflow and no longer changes
    // (both within tolerance x Q_in), at most max_fluid_steps.
    LoopOutcome run_to_steady_state(SteadyPhaseState& phase, PermeabilityPhase which) {
        if (phase.steady || phase.steps >= perm_.max_fluid_steps)
            return {};
        FluidCoupling& fluid = sim_.fluid();
        RunLoop loop([&] { sim_.step_fluid_only(phase.dt); }, [&] { return phase.steps; });
        loop.observe([&] {
            ++phase.steps;
            const auto& rate = fluid.side_inflow_rate();
            phase.inflow = rate[static_cast<std::size_t>(WallSide::left)];
            phase.outflow = -rate[static_cast<std::size_t>(WallSide::right)];
            const FluidBalanceReport balance = fluid.balance_report();
            const double k = permeability(0.5 * (phase.inflow + phase.outflow),
                                          fluid.parameters().fluid.viscosity, rec_.geometry);
            rec_.samples.push_back({which, phase.steps, fluid.time(), phase.dt, phase.inflow,
                                    phase.outflow, k, balance.relative_error, balance.stored});
            if (!std::isfinite(phase.inflow) || !std::isfinite(phase.outflow))
                throw SimulationError(fmt::format("permeability test: non-finite flow after {} "
                                                  "fluid steps ({} phase)",
                                                  phase.steps, phase_label(which)));
            if (phase.detector.observe(phase.inflow, phase.outflow)) {
                phase.steady = true;
                loop.stop("steady");
                return;
            }
            phase.dt *= perm_.fluid_step_growth;
            if (phase.steps >= perm_.max_fluid_steps)
                loop.stop("not steady");
            else
                checkpoint_if_due();
        });
        session_.poll_stop_request(loop, {}, 1); // a fluid-only step takes a while
        return loop.run();
    }

    // After phase 1: its permeability; phase 2 next, or the end without settling.
    void end_frozen() {
        const SteadyPhaseState& first = rec_.frozen;
        rec_.frozen_fluid_time = sim_.fluid().time() - first.start_time;
        say(fmt::format("steady after {} fluid steps, {:.4g} s of fluid time: k = {:.4g} m^2",
                        first.steps, rec_.frozen_fluid_time, phase_permeability(first)));
        if (!first.steady)
            throw SimulationError(fmt::format(
                "permeability test: the flow is not steady after {} fluid steps (Q_in {:.4g}, "
                "Q_out {:.4g} m^3/s); raise permeability.max_fluid_steps or steady_tolerance",
                first.steps, first.inflow, first.outflow));
        rec_.settle_origin = sim_.step_count();
        rec_.settling = {perm_.settle_kinetic_fraction, 5, 0.0, 0};
        rec_.phase =
            perm_.settle_max_steps > 0 ? PermeabilityPhase::settling : PermeabilityPhase::finished;
    }

    // Phase 2: coupled steps until the skeleton has settled under the seepage forces (the
    // kinetic energy below settle_kinetic_fraction x its peak), checked every 1000 steps,
    // at most settle_max_steps.
    LoopOutcome settle() {
        RunLoop loop([&] { sim_.step(); }, [&] { return sim_.step_count(); });
        loop.after_step(
            [&](std::int64_t step) {
                const std::int64_t done = step - rec_.settle_origin;
                return done % 1000 == 0 || done == perm_.settle_max_steps;
            },
            [&] {
                rec_.coupled_steps = sim_.step_count() - rec_.settle_origin;
                session_.check_health(sim_);
                if (rec_.settling.observe(sim_.kinetic_energy())) {
                    rec_.skeleton_settled = true;
                    loop.stop("settled");
                } else if (rec_.coupled_steps >= perm_.settle_max_steps) {
                    loop.stop("not settled");
                } else {
                    checkpoint_if_due();
                }
            });
        session_.poll_stop_request(loop);
        const LoopOutcome outcome = loop.run();
        if (!outcome.interrupted()) {
            say(fmt::format("{} coupled steps, kinetic energy {:.3g} J (peak {:.3g} J){}",
                            rec_.coupled_steps, sim_.kinetic_energy(), rec_.settling.peak_energy,
                            rec_.skeleton_settled ? "" : ", not settled"));
            rec_.settled = start_steady_phase();
            rec_.phase = PermeabilityPhase::settled;
        }
        return outcome;
    }

    double phase_permeability(const SteadyPhaseState& phase) const {
        return permeability(0.5 * (phase.inflow + phase.outflow), config_.fluid.fluid.viscosity,
                            rec_.geometry);
    }

  private:
    SteadyPhaseState start_steady_phase() const {
        SteadyPhaseState phase;
        phase.dt = sim_.time_step();
        phase.start_time = sim_.fluid().time();
        phase.detector.tolerance = perm_.steady_tolerance;
        return phase;
    }
    void checkpoint_if_due() {
        if (session_.checkpoint_due(sim_.step_count()))
            checkpoint();
    }

    const CaseConfig& config_;
    const PermeabilityConfig& perm_;
    const RunOptions& options_;
    RunSession& session_;
    Simulation& sim_;
    PermeabilityRecorder& rec_;
};

ScenarioResult permeability_result(const CaseConfig& config, Simulation& sim,
                                   const PermeabilityRecorder& rec, const PermeabilityRun& run,
                                   const std::string& stop_reason, int stop_signal,
                                   double wall_seconds, int threads) {
    FluidCoupling& fluid = sim.fluid();
    // The permeability of the last steady phase: phase 3 once it started, else phase 1.
    const bool settled_phase = rec.settled.dt > 0.0;
    const SteadyPhaseState& last = settled_phase ? rec.settled : rec.frozen;
    const FluidBalanceReport balance = fluid.balance_report();
    const auto& sides = config.fluid.boundaries;
    Summary s;
    add_specimen_keys(s, config, sim, rec.porosity);
    s.value("domains", fluid.network().domain_count());
    s.value("channels", fluid.network().channels().size());
    s.quantity("permeability", run.phase_permeability(last), unit::m2);
    s.quantity("permeability_before_settling", run.phase_permeability(rec.frozen), unit::m2);
    fluid.evaluate_all_apertures(sim.particles(), sim.bonds(), sim.contacts());
    s.quantity("lattice_estimate", lattice_estimate(fluid, sim.particles()), unit::m2);
    s.quantity("q_in", last.inflow, unit::m3_per_s);
    s.quantity("q_out", last.outflow, unit::m3_per_s);
    s.value("flow_imbalance_relative", std::abs(last.inflow - last.outflow) / last.inflow);
    s.value("steady", last.steady);
    s.quantity("time_to_steady_state", rec.frozen_fluid_time, unit::second);
    s.value("fluid_steps", rec.frozen.steps + (rec.coupled_steps > 0 ? last.steps : 0));
    s.value("coupled_steps", rec.coupled_steps);
    s.value("skeleton_settled", rec.skeleton_settled);
    s.value("fluid_scheme", fluid_scheme_name(fluid.parameters().solver.scheme));
    s.value("fluid_linear_solver",
            fluid_linear_solver_name(fluid.parameters().solver.linear_solver));
    s.value("fluid_balance_relative_error", balance.relative_error);
    s.quantity("fluid_balance_residual", balance.residual, unit::m3);
    s.quantity("inlet_pressure", sides[0].pressure, unit::mpa);
    s.quantity("outlet_pressure", sides[1].pressure, unit::mpa);
    s.quantity("flow_length", rec.geometry.length, unit::metre);
    s.quantity("flow_height", rec.geometry.height, unit::metre);
    s.quantity("viscosity", config.fluid.fluid.viscosity, unit::pa_s);
    s.quantity("zero_load_aperture", config.fluid.channel.zero_load_aperture, unit::metre);
    s.quantity("closure_stress", config.fluid.channel.closure_stress, unit::mpa);
    s.quantity("confinement_x", config.confinement.stress_x, unit::mpa);
    s.quantity("confinement_y", config.confinement.stress_y, unit::mpa);
    s.value("confinement_steps", rec.confinement.steps);
    s.value("topology_changes", fluid.statistics().topology_changes);
    s.value("floor_hits", fluid.inventory().counters.floor_hits);
    add_time_step_keys(s, config, sim, rec.stable_time_step);
    s.quantity("simulated_time", sim.time(), unit::second);
    s.quantity("fluid_time", fluid.time(), unit::second);
    s.quantity("wall_time", wall_seconds, unit::second);
    s.value("threads", threads);
    s.value("interrupted", stop_signal != 0);
    s.value("stop_reason", stop_reason);
    ScenarioResult r;
    r.summary = std::move(s.json());
    r.timeseries_csv = timeseries_csv(rec.samples);
    r.cracks = sim.cracks();
    r.particles = sim.particles();
    r.bonds = sim.bonds();
    r.thickness = config.rock.thickness;
    r.snapshots = rec.snapshots;
    r.stop_signal = stop_signal;
    return r;
}

} // namespace

ScenarioResult run_permeability(const CaseConfig& config, const RunOptions& options) {
    RunSession session(config, options, "permeability");
    std::unique_ptr<Simulation> owned;
    PermeabilityRecorder rec;
    if (session.resuming()) {
        rec = read_permeability_section(session.read_checkpoint(owned),
                                        options.checkpoint_file.string());
    } else {
        Specimen specimen = build_specimen(config, confinement_walls(config));
        owned = std::move(specimen.simulation);
        session.progress().message(fmt::format("{} particles, {} bonds, dt = {:.3g} s",
                                               owned->particles().size(), owned->bonds().size(),
                                               owned->time_step()));
        rec.porosity = specimen.packing.porosity;
        rec.stable_time_step = specimen.stable_time_step;
        rec.borehole_ring = borehole_ring_particles(specimen.packing);
        rec.confinement = start_confinement(*owned, config.confinement);
    }
    Simulation& sim = *owned;
    session.set_health_limits(platen_health_limits(sim));
    PermeabilityRun run(config, options, session, sim, rec);
    LoopOutcome outcome;
    if (rec.phase == PermeabilityPhase::confinement && !(outcome = run.confine()).interrupted())
        run.start_flow();
    if (rec.phase == PermeabilityPhase::frozen && !outcome.interrupted() &&
        !(outcome = run.run_to_steady_state(rec.frozen, PermeabilityPhase::frozen)).interrupted())
        run.end_frozen();
    if (rec.phase == PermeabilityPhase::settling && !outcome.interrupted())
        outcome = run.settle();
    if (rec.phase == PermeabilityPhase::settled && !outcome.interrupted() &&
        !(outcome = run.run_to_steady_state(rec.settled, PermeabilityPhase::settled)).interrupted())
        rec.phase = PermeabilityPhase::finished;
    run.checkpoint(); // on a stop request, or the finished test (--resume reports it again)
    if (rec.phase == PermeabilityPhase::confinement) { // stopped while confining: no fluid yet
        ScenarioResult r;
        Summary s;
        s.value("scenario", scenario_name(config.scenario));
        s.value("title", config.title);
        s.value("phase", "confinement");
        s.value("confinement_steps", rec.confinement.steps);
        s.value("steps", sim.step_count());
        s.quantity("wall_time", session.total_wall_seconds(), unit::second);
        s.value("interrupted", true);
        s.value("stop_reason", "interrupted");
        r.summary = std::move(s.json());
        r.timeseries_csv = timeseries_csv(rec.samples);
        r.stop_signal = outcome.stop_signal;
        return r;
    }
    const SteadyPhaseState& last = rec.settled.dt > 0.0 ? rec.settled : rec.frozen;
    const std::string stop_reason =
        outcome.interrupted() ? "interrupted" : (last.steady ? "steady" : "not steady");
    if (!outcome.interrupted()) {
        run.snapshot("steady");
        run.say(fmt::format("k = {:.4g} m^2 (Q_in {:.4g}, Q_out {:.4g} m^3/s)",
                            run.phase_permeability(last), last.inflow, last.outflow));
    }
    return permeability_result(config, sim, rec, run, stop_reason, outcome.stop_signal,
                               session.total_wall_seconds(), options.threads);
}

} // namespace hfdem
