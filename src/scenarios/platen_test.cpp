#include "scenarios/platen_test.hpp"

#include "analysis/strain_gauge.hpp"
#include "core/constants.hpp"
#include "core/error.hpp"
#include "core/stop_signal.hpp"
#include "io/summary.hpp"
#include "scenarios/run_session.hpp"
#include "scenarios/snapshot.hpp"
#include "scenarios/specimen_setup.hpp"
#include "scenarios/summary_keys.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <iterator>
#include <memory>
#include <omp.h>
#include <optional>

namespace hfdem {

namespace {
// Share of the width and of the platen distance the central gauge region spans.
constexpr double gauge_region_fraction = 0.5;

// Particles of the left and right edge chains: their mean x gives the lateral strain.
struct LateralGauge {
    std::vector<std::int32_t> left, right;
    double width(const Particles& p) const {
        auto mean_x = [&](const std::vector<std::int32_t>& ids) {
            double sum = 0.0;
            for (auto id : ids)
                sum += p.position[static_cast<std::size_t>(id)].x;
            return sum / static_cast<double>(ids.size());
        };
        return mean_x(right) - mean_x(left);
    }
};

LateralGauge make_gauge(const Particles& p, double tolerance) {
    double lo = 1e300, hi = -1e300;
    for (std::size_t k = 0; k < p.size(); ++k) {
        lo = std::min(lo, p.position[k].x - p.radius[k]);
        hi = std::max(hi, p.position[k].x + p.radius[k]);
    }
    LateralGauge g;
    for (std::size_t k = 0; k < p.size(); ++k) {
        if (p.position[k].x - p.radius[k] < lo + tolerance)
            g.left.push_back(static_cast<std::int32_t>(k));
        if (p.position[k].x + p.radius[k] > hi - tolerance)
            g.right.push_back(static_cast<std::int32_t>(k));
    }
    return g;
}

std::string timeseries_csv(const std::vector<PlatenSample>& samples) {
    std::string out = "step,time_s,axial_strain,lateral_strain,platen_force_n,axial_stress_mpa,"
                      "cracks_tensile,cracks_shear,kinetic_energy_j,intact_bonds,"
                      "gauge_axial_strain,gauge_lateral_strain\n";
    auto it = std::back_inserter(out);
    for (const auto& s : samples)
        fmt::format_to(it, "{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{},{},{:.6g},{},{:.9g},{:.9g}\n",
                       s.step, s.time, s.axial_strain, s.lateral_strain, s.platen_force,
                       s.axial_stress / mpa, s.cracks_tensile, s.cracks_shear, s.kinetic_energy,
                       s.intact_bonds, s.gauge_axial_strain, s.gauge_lateral_strain);
    return out;
}

// The strains where the stress first crosses `level` before `end`, interpolated
// linearly between the two samples around the crossing.
struct Crossing {
    double axial = 0.0, lateral = 0.0, gauge_axial = 0.0, gauge_lateral = 0.0;
};
std::optional<Crossing> first_crossing(const std::vector<PlatenSample>& s, std::size_t end,
                                       double level) {
    for (std::size_t k = 1; k <= end && k < s.size(); ++k) {
        if (s[k].axial_stress >= level && s[k - 1].axial_stress < level) {
            const double f =
                (level - s[k - 1].axial_stress) / (s[k].axial_stress - s[k - 1].axial_stress);
            const auto at = [&](double PlatenSample::*field) {
                return s[k - 1].*field + f * (s[k].*field - s[k - 1].*field);
            };
            return Crossing{at(&PlatenSample::axial_strain), at(&PlatenSample::lateral_strain),
                            at(&PlatenSample::gauge_axial_strain),
                            at(&PlatenSample::gauge_lateral_strain)};
        }
    }
    return std::nullopt;
}
} // namespace

ElasticFit fit_elastic(const std::vector<PlatenSample>& samples, std::size_t peak_index,
                       double low_fraction, double high_fraction) {
    ElasticFit fit;
    if (samples.empty())
        return fit;
    const double peak = samples[peak_index].axial_stress;
    const auto lo = first_crossing(samples, peak_index, low_fraction * peak);
    const auto hi = first_crossing(samples, peak_index, high_fraction * peak);
    if (!lo || !hi)
        return fit;
    const double stress = (high_fraction - low_fraction) * peak;
    if (hi->axial > lo->axial) {
        fit.young_modulus = stress / (hi->axial - lo->axial);
        fit.poisson_ratio = (hi->lateral - lo->lateral) / (hi->axial - lo->axial);
        fit.valid = true;
    }
    if (hi->gauge_axial > lo->gauge_axial) {
        fit.gauge_young_modulus = stress / (hi->gauge_axial - lo->gauge_axial);
        fit.gauge_poisson_ratio =
            (hi->gauge_lateral - lo->gauge_lateral) / (hi->gauge_axial - lo->gauge_axial);
        fit.gauge_valid = true;
    }
    return fit;
}

namespace {

// Loading geometry measured once on the bonded specimen, before any step.
void measure_reference(const Simulation& sim, const CaseConfig& config, PlatenRecorder& rec) {
    const Particles& p = sim.particles();
    rec.height0 = sim.walls()[WallSide::top].position - sim.walls()[WallSide::bottom].position;
    const LateralGauge gauge = make_gauge(p, 0.5 * config.packing.radius_min);
    rec.gauge_left = gauge.left;
    rec.gauge_right = gauge.right;
    rec.width0 = gauge.width(p);
    double x_lo = 1e300, x_hi = -1e300;
    for (std::size_t k = 0; k < p.size(); ++k) {
        x_lo = std::min(x_lo, p.position[k].x - p.radius[k]);
        x_hi = std::max(x_hi, p.position[k].x + p.radius[k]);
    }
    rec.loaded_width = x_hi - x_lo; // specimen width carrying the platen force
    // The gauge region: the central box of gauge_region_fraction of the width and of the
    // platen distance, away from the platens and the free sides.
    const double y_lo = sim.walls()[WallSide::bottom].position;
    const double margin = 0.5 * (1.0 - gauge_region_fraction);
    const Vec2 lo{x_lo + margin * rec.loaded_width, y_lo + margin * rec.height0};
    const Vec2 hi{x_hi - margin * rec.loaded_width, y_lo + (1.0 - margin) * rec.height0};
    rec.gauge_region = particles_in_box(p.position, lo, hi);
    rec.gauge_reference.clear();
    for (auto id : rec.gauge_region)
        rec.gauge_reference.push_back(p.position[static_cast<std::size_t>(id)]);
}

// The central gauge's strain now (analysis/strain_gauge.hpp).
GaugeStrain gauge_region_strain(const Particles& p, const PlatenRecorder& rec) {
    std::vector<Vec2> now;
    now.reserve(rec.gauge_region.size());
    for (auto id : rec.gauge_region)
        now.push_back(p.position[static_cast<std::size_t>(id)]);
    return gauge_strain(rec.gauge_reference, now);
}

PlatenSample take_sample(const Simulation& sim, const PlatenRecorder& rec,
                         const LateralGauge& gauge, double thickness) {
    const Wall& top = sim.walls()[WallSide::top];
    const Wall& bottom = sim.walls()[WallSide::bottom];
    PlatenSample s;
    s.step = sim.step_count();
    s.time = sim.time();
    s.axial_strain = (rec.height0 - (top.position - bottom.position)) / rec.height0;
    s.lateral_strain = (gauge.width(sim.particles()) - rec.width0) / rec.width0;
    s.platen_force = 0.5 * (top.normal_force + bottom.normal_force);
    s.axial_stress = s.platen_force / (rec.loaded_width * thickness);
    for (const auto& c : sim.cracks())
        (c.mode == CrackMode::tensile ? s.cracks_tensile : s.cracks_shear)++;
    s.kinetic_energy = sim.kinetic_energy();
    s.intact_bonds = static_cast<std::int64_t>(sim.intact_bond_count());
    const GaugeStrain g = gauge_region_strain(sim.particles(), rec);
    if (g.valid) {
        s.gauge_axial_strain = -g.yy;
        s.gauge_lateral_strain = g.xx;
    }
    return s;
}

// A new platen test: the specimen between the platens (bottom fixed, top moving at
// strain rate x h0; no side walls) and its reference geometry.
std::unique_ptr<Simulation> start_platen_test(const CaseConfig& config, PlatenRecorder& rec) {
    Specimen specimen = build_specimen(config, platen_test_walls);
    Wall& top = specimen.simulation->walls()[WallSide::top];
    Wall& bottom = specimen.simulation->walls()[WallSide::bottom];
    top.control = WallControl::velocity;
    top.inward_velocity = config.loading.strain_rate * (top.position - bottom.position);
    bottom.control = WallControl::fixed;
    measure_reference(*specimen.simulation, config, rec);
    rec.porosity = specimen.packing.porosity;
    rec.stable_time_step = specimen.stable_time_step;
    return std::move(specimen.simulation);
}

// The post-peak stop: the stress below the fraction of the peak AND the platen gone on
// past the peak strain, so that a local break at a platen contact (a dip the specimen
// recovers from) does not end the test; or the strain limit.
std::string platen_stop_reason(const LoadingConfig& loading, const PlatenRecorder& rec) {
    const PlatenSample& s = rec.samples.back();
    const double peak_strain = rec.samples[static_cast<std::size_t>(rec.peak.step)].axial_strain;
    if (rec.peak.value > 0.0 && s.axial_stress < loading.stop_fraction_of_peak * rec.peak.value &&
        s.axial_strain > (1.0 + loading.stop_strain_beyond_peak) * peak_strain)
        return fmt::format("stress fell below {} x peak, {} x peak strain past the peak",
                           loading.stop_fraction_of_peak, loading.stop_strain_beyond_peak);
    if (s.axial_strain >= loading.max_strain)
        return "axial strain reached loading.max_strain";
    return {};
}

// The snapshots of a finished test: the peak (from the state kept at the running peak;
// the post-peak stop has confirmed it) and the end.
std::vector<SnapshotEntry> end_snapshots(const CaseConfig& config, const RunOptions& options,
                                         const Simulation& sim, const SimulationState& peak) {
    std::vector<SnapshotEntry> entries;
    const auto write = [&](const Simulation& at, const char* label) {
        entries.push_back(write_snapshot_files(
            options.output_dir, take_snapshot(at, label, at.time()), options.vtk_encoding));
    };
    if (peak.step == sim.step_count()) {
        write(sim, "peak");
    } else {
        Simulation at_peak(Particles{}, Walls{}, mechanics_parameters(config));
        at_peak.restore(peak);
        write(at_peak, "peak");
    }
    write(sim, "final");
    return entries;
}

ProgressStatus platen_progress(const LoadingConfig& loading, const PlatenRecorder& rec) {
    const PlatenSample& s = rec.samples.back();
    ProgressStatus st;
    st.phase = "loading";
    st.step = s.step;
    st.time = s.time;
    st.cracks_tensile = s.cracks_tensile;
    st.cracks_shear = s.cracks_shear;
    st.detail = fmt::format("strain {:.4f} % | stress {:.2f} MPa (peak {:.2f})",
                            100.0 * s.axial_strain, s.axial_stress / mpa, rec.peak.value / mpa);
    // The platen moves at a constant speed, so the strain grows linearly with the steps:
    // the steps left to loading.max_strain, a bound (the post-peak criterion may stop the
    // test earlier).
    const PlatenSample& first = rec.samples.front();
    const double rate = (s.axial_strain - first.axial_strain) /
                        static_cast<double>(std::max<std::int64_t>(1, s.step - first.step));
    if (rate > 0.0) {
        st.remaining_steps = (loading.max_strain - s.axial_strain) / rate;
        st.eta_is_bound = true;
    }
    return st;
}

} // namespace

PlatenTestRun run_platen_test(const CaseConfig& config, const RunOptions& options) {
    RunSession session(config, options, scenario_name(config.scenario));
    std::unique_ptr<Simulation> owned;
    PlatenRecorder rec;
    if (session.resuming()) {
        const Checkpoint checkpoint = session.read_checkpoint(owned);
        rec = read_platen_section(checkpoint.scenario, owned->particles().size(),
                                  options.checkpoint_file.string());
        if (rec.samples.empty())
            throw CheckpointError(fmt::format("checkpoint {} refused: it holds no samples",
                                              options.checkpoint_file.string()));
    } else {
        owned = start_platen_test(config, rec);
    }
    Simulation& sim = *owned;
    session.set_health_limits(platen_health_limits(sim));
    const LateralGauge gauge{rec.gauge_left, rec.gauge_right};
    const double thickness = config.rock.thickness;
    if (rec.samples.empty()) {
        rec.samples.push_back(take_sample(sim, rec, gauge, thickness));
        rec.peak_state = sim.state();
    }
    const std::int64_t session_first_step = sim.step_count();

    // A sample every output interval; after its health check, the stop test, else a
    // periodic checkpoint when one is due (so a checkpoint holds a state that passed it).
    RunLoop loop([&] { sim.step(); }, [&] { return sim.step_count(); });
    loop.after_step(every_steps(config.output.interval_steps, rec.samples.front().step), [&] {
        session.check_health(sim); // the last checkpoint stays the last good state
        rec.samples.push_back(take_sample(sim, rec, gauge, thickness));
        const PlatenSample& s = rec.samples.back();
        if (rec.peak.observe(s.axial_stress, static_cast<std::int64_t>(rec.samples.size() - 1),
                             s.time))
            rec.peak_state = sim.state();
        rec.stop_reason = platen_stop_reason(config.loading, rec);
        if (!rec.stop_reason.empty())
            loop.stop(rec.stop_reason);
        else if (session.checkpoint_due(sim.step_count()))
            session.write_checkpoint(sim, platen_section(rec));
    });
    session.poll_stop_request(loop, [&](double wall) {
        session.progress().update(platen_progress(config.loading, rec), wall);
    });
    const LoopOutcome outcome = rec.stop_reason.empty() ? loop.run() : LoopOutcome{};
    session.progress().finish();
    // At the end (the final state) or on a stop request (the state of this step).
    session.write_checkpoint(sim, platen_section(rec));
    PlatenTestRun run;
    if (!outcome.interrupted())
        run.result.snapshots = end_snapshots(config, options, sim, rec.peak_state);
    const double wall_seconds = session.total_wall_seconds();

    run.samples = rec.samples;
    run.gauge_region_particles = rec.gauge_region.size();
    run.peak_index = static_cast<std::size_t>(rec.peak.step);
    run.stop_reason = outcome.interrupted()
                          ? fmt::format("interrupted by {} at step {}",
                                        stop_signal_name(outcome.stop_signal), sim.step_count())
                          : rec.stop_reason;
    ScenarioResult& r = run.result;
    r.stop_signal = outcome.stop_signal;
    const PlatenSample& last = run.samples.back();
    const PlatenSample& peak = run.samples[run.peak_index];
    double energy_tensile = 0.0, energy_shear = 0.0;
    for (const auto& c : sim.cracks())
        (c.mode == CrackMode::tensile ? energy_tensile : energy_shear) += c.energy;
    Summary s;
    add_specimen_keys(s, config, sim, rec.porosity);
    add_time_step_keys(s, config, sim, rec.stable_time_step);
    s.quantity("simulated_time", sim.time(), unit::second);
    s.quantity("wall_time", wall_seconds, unit::second);
    s.value("threads", options.threads);
    // Of this session: a resumed run counts the steps it did itself.
    s.value("particle_steps_per_s", static_cast<double>(sim.particles().size()) *
                                        static_cast<double>(sim.step_count() - session_first_step) /
                                        session.wall_seconds());
    s.value("density_scaling", config.time.density_scaling);
    s.quantity("strain_rate", config.loading.strain_rate, unit::per_second);
    s.quantity("peak_platen_force", peak.platen_force, unit::newton);
    s.value("peak_axial_strain", peak.axial_strain);
    s.value("final_axial_strain", last.axial_strain);
    s.value("cracks_tensile", last.cracks_tensile);
    s.value("cracks_shear", last.cracks_shear);
    s.quantity("crack_energy_tensile", energy_tensile, unit::joule);
    s.quantity("crack_energy_shear", energy_shear, unit::joule);
    s.value("neighbour_rebuilds", sim.neighbour_rebuilds());
    s.value("stop_reason", run.stop_reason);
    s.value("interrupted", outcome.interrupted());
    r.summary = std::move(s.json());
    r.timeseries_csv = timeseries_csv(run.samples);
    r.cracks = sim.cracks();
    r.particles = sim.particles();
    r.bonds = sim.bonds();
    r.thickness = thickness;
    return run;
}

ScenarioResult run_ucs(const CaseConfig& config, const RunOptions& options) {
    PlatenTestRun run = run_platen_test(config, options);
    const ElasticFit fit = fit_elastic(run.samples, run.peak_index, config.loading.elastic_fit_low,
                                       config.loading.elastic_fit_high);
    Summary s;
    s.json() = std::move(run.result.summary);
    s.quantity("ucs", run.samples[run.peak_index].axial_stress, unit::mpa);
    // The specimen's measured (macroscopic) constants, named apart from the case's
    // particle modulus rock.young_modulus_gpa (E_p) and rock.poisson_ratio (nu_p).
    s.quantity("specimen_young_modulus",
               fit.valid ? std::optional(fit.young_modulus) : std::nullopt, unit::gpa);
    s.value("specimen_poisson_ratio", fit.valid ? nlohmann::ordered_json(fit.poisson_ratio)
                                                : nlohmann::ordered_json(nullptr));
    // The same secants with the strains of the central gauge region (the least-squares
    // fit of its particles' displacements), named apart from the platen/edge readings.
    s.quantity("specimen_young_modulus_gauge",
               fit.gauge_valid ? std::optional(fit.gauge_young_modulus) : std::nullopt, unit::gpa);
    s.value("specimen_poisson_ratio_gauge", fit.gauge_valid
                                                ? nlohmann::ordered_json(fit.gauge_poisson_ratio)
                                                : nlohmann::ordered_json(nullptr));
    s.value("gauge_region_particles", run.gauge_region_particles);
    s.value("elastic_fit_range", nlohmann::ordered_json::array({config.loading.elastic_fit_low,
                                                                config.loading.elastic_fit_high}));
    run.result.summary = std::move(s.json());
    return std::move(run.result);
}

ScenarioResult run_brazilian(const CaseConfig& config, const RunOptions& options) {
    PlatenTestRun run = run_platen_test(config, options);
    // sigma_t = 2 F_peak / (pi d t) (section 12)
    const double diameter = config.packing.shape.diameter;
    const double force = run.samples[run.peak_index].platen_force;
    Summary s;
    s.json() = std::move(run.result.summary);
    s.quantity("tensile_strength", 2.0 * force / (pi * diameter * config.rock.thickness),
               unit::mpa);
    run.result.summary = std::move(s.json());
    return std::move(run.result);
}

} // namespace hfdem
