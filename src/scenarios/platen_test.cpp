#include "scenarios/platen_test.hpp"

#include "core/constants.hpp"
#include "core/error.hpp"
#include "core/stop_signal.hpp"
#include "core/wall_clock.hpp"
#include "hfdem/version.hpp"
#include "io/checkpoint.hpp"
#include "io/progress_line.hpp"
#include "scenarios/specimen_setup.hpp"
#include "simulation/numerical_guard.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <iostream>
#include <iterator>
#include <memory>
#include <omp.h>
#include <stdexcept>

namespace hfdem {

namespace {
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
                      "cracks_tensile,cracks_shear,kinetic_energy_j,intact_bonds\n";
    auto it = std::back_inserter(out);
    for (const auto& s : samples)
        fmt::format_to(it, "{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{},{},{:.6g},{}\n", s.step,
                       s.time, s.axial_strain, s.lateral_strain, s.platen_force,
                       s.axial_stress / mpa, s.cracks_tensile, s.cracks_shear, s.kinetic_energy,
                       s.intact_bonds);
    return out;
}

// Linear interpolation of the first sample crossing `level` before `end`.
bool first_crossing(const std::vector<PlatenSample>& s, std::size_t end, double level,
                    double& strain, double& lateral) {
    for (std::size_t k = 1; k <= end && k < s.size(); ++k) {
        if (s[k].axial_stress >= level && s[k - 1].axial_stress < level) {
            const double f =
                (level - s[k - 1].axial_stress) / (s[k].axial_stress - s[k - 1].axial_stress);
            strain = s[k - 1].axial_strain + f * (s[k].axial_strain - s[k - 1].axial_strain);
            lateral = s[k - 1].lateral_strain + f * (s[k].lateral_strain - s[k - 1].lateral_strain);
            return true;
        }
    }
    return false;
}
} // namespace

ElasticFit fit_elastic(const std::vector<PlatenSample>& samples, std::size_t peak_index,
                       double low_fraction, double high_fraction) {
    ElasticFit fit;
    if (samples.empty())
        return fit;
    const double peak = samples[peak_index].axial_stress;
    double e_lo, l_lo, e_hi, l_hi;
    if (!first_crossing(samples, peak_index, low_fraction * peak, e_lo, l_lo) ||
        !first_crossing(samples, peak_index, high_fraction * peak, e_hi, l_hi) || e_hi <= e_lo)
        return fit;
    fit.young_modulus = (high_fraction - low_fraction) * peak / (e_hi - e_lo);
    fit.poisson_ratio = (l_hi - l_lo) / (e_hi - e_lo);
    fit.valid = true;
    return fit;
}

namespace {
// Between two looks at the stop request the loop runs a burst of steps, sized to take
// about this long, so that a signal is answered within a fraction of a second.
constexpr double burst_seconds_low = 0.05, burst_seconds_high = 0.2;
constexpr std::int64_t first_burst_steps = 16;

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
    return s;
}

void throw_if_unhealthy(const Simulation& sim, const HealthLimits& limits) {
    if (const auto diagnosis = check_numerical_health(sim, limits))
        throw SimulationError(diagnosis->message());
}
} // namespace

PlatenTestRun run_platen_test(const CaseConfig& config, const RunOptions& options) {
    const auto session_start = std::chrono::steady_clock::now();
    omp_set_num_threads(options.threads);
    const std::uint64_t fingerprint = case_fingerprint(config);

    std::unique_ptr<Simulation> owned;
    PlatenRecorder rec;
    if (options.resume) {
        Checkpoint checkpoint = read_checkpoint(options.checkpoint_file, fingerprint);
        owned = std::make_unique<Simulation>(Particles{}, Walls{}, mechanics_parameters(config));
        try {
            owned->restore(checkpoint.simulation);
        } catch (const std::invalid_argument& e) {
            throw CheckpointError(fmt::format("checkpoint {} refused: {}",
                                              options.checkpoint_file.string(), e.what()));
        }
        rec = std::move(checkpoint.recorder);
        if (rec.samples.empty())
            throw CheckpointError(fmt::format("checkpoint {} refused: it holds no samples",
                                              options.checkpoint_file.string()));
        if (checkpoint.hfdem_version != version_string)
            std::cerr << fmt::format("hfdem: warning: the checkpoint was written by hfdem {}, "
                                     "this is hfdem {}; the results may differ from those of an "
                                     "uninterrupted run\n",
                                     checkpoint.hfdem_version, version_string);
        if (!options.quiet)
            std::cerr << fmt::format(
                "[{}] resuming from {} at step {} (t = {:.6g} s)\n", scenario_name(config.scenario),
                options.checkpoint_file.string(), owned->step_count(), owned->time());
    } else {
        // Platens only: bottom fixed, top moving; no side walls (no confinement).
        Specimen specimen = build_specimen(config, platen_test_walls);
        owned = std::move(specimen.simulation);
        Wall& top = owned->walls()[WallSide::top];
        Wall& bottom = owned->walls()[WallSide::bottom];
        top.control = WallControl::velocity;
        top.inward_velocity =
            config.loading.strain_rate * (top.position - bottom.position); // strain rate x h0
        bottom.control = WallControl::fixed;
        measure_reference(*owned, config, rec);
        rec.porosity = specimen.packing.porosity;
        rec.stable_time_step = specimen.stable_time_step;
    }
    Simulation& sim = *owned;
    const LateralGauge gauge{rec.gauge_left, rec.gauge_right};
    const double thickness = config.rock.thickness;
    if (rec.samples.empty())
        rec.samples.push_back(take_sample(sim, rec, gauge, thickness));
    const HealthLimits limits = platen_health_limits(sim);
    const std::int64_t session_first_step = sim.step_count();

    // Checkpoints: only at the end of an output interval, after the health check, so
    // a checkpoint always holds a state that passed it.
    auto last_checkpoint_time = session_start;
    std::int64_t last_checkpoint_step = sim.step_count();
    const auto write_checkpoint_now = [&] {
        if (options.checkpoint_file.empty())
            return;
        Checkpoint checkpoint;
        checkpoint.case_fingerprint = fingerprint;
        checkpoint.hfdem_version = version_string;
        checkpoint.simulation = sim.state();
        checkpoint.recorder = rec;
        checkpoint.recorder.wall_seconds = rec.wall_seconds + seconds_since(session_start);
        write_checkpoint(options.checkpoint_file, checkpoint);
        last_checkpoint_time = std::chrono::steady_clock::now();
        last_checkpoint_step = sim.step_count();
    };
    const auto checkpoint_due = [&] {
        const CheckpointConfig& c = config.checkpoint;
        return (c.interval_steps > 0 &&
                sim.step_count() - last_checkpoint_step >= c.interval_steps) ||
               (c.interval_wall_s > 0.0 &&
                seconds_since(last_checkpoint_time) >= c.interval_wall_s);
    };

    const std::int64_t interval = config.output.interval_steps;
    std::int64_t burst = std::min(interval, first_burst_steps);
    int stop_signal = 0;
    ProgressLine progress = ProgressLine::for_stderr(scenario_name(config.scenario), options.quiet);
    while (rec.stop_reason.empty()) {
        // Advance to the next sample in bursts; a burst only decides when the stop
        // request is looked at, never what is computed.
        const std::int64_t next_sample = rec.samples.back().step + interval;
        while (sim.step_count() < next_sample) {
            const std::int64_t steps = std::min(burst, next_sample - sim.step_count());
            const auto burst_start = std::chrono::steady_clock::now();
            sim.run(steps);
            const double seconds = seconds_since(burst_start);
            if (seconds < burst_seconds_low && steps == burst)
                burst = std::min(2 * burst, interval);
            else if (seconds > burst_seconds_high)
                burst = std::max<std::int64_t>(1, burst / 2);
            if (options.stop_signal && (stop_signal = options.stop_signal()) != 0)
                break;
        }
        if (stop_signal != 0)
            break;

        throw_if_unhealthy(sim, limits); // the last checkpoint stays the last good state
        const PlatenSample s = take_sample(sim, rec, gauge, thickness);
        rec.samples.push_back(s);
        if (s.axial_stress > rec.peak_stress) {
            rec.peak_stress = s.axial_stress;
            rec.peak_index = rec.samples.size() - 1;
        }
        if (const double wall = seconds_since(session_start); progress.due(wall)) {
            ProgressStatus st;
            st.phase = "loading";
            st.step = s.step;
            st.time = s.time;
            st.cracks_tensile = s.cracks_tensile;
            st.cracks_shear = s.cracks_shear;
            st.detail =
                fmt::format("strain {:.4f} % | stress {:.2f} MPa (peak {:.2f})",
                            100.0 * s.axial_strain, s.axial_stress / mpa, rec.peak_stress / mpa);
            // The platen moves at a constant speed, so the strain grows linearly with the
            // steps: the steps left to loading.max_strain, a bound (the post-peak
            // criterion may stop the test earlier).
            const PlatenSample& first = rec.samples.front();
            const double rate = (s.axial_strain - first.axial_strain) /
                                static_cast<double>(std::max<std::int64_t>(1, s.step - first.step));
            if (rate > 0.0) {
                st.remaining_steps = (config.loading.max_strain - s.axial_strain) / rate;
                st.eta_is_bound = true;
            }
            progress.update(st, wall);
        }
        // Post-peak: the stress is below the fraction of the peak AND the platen has gone
        // on past the peak strain, so a local break at a platen contact (a dip the
        // specimen recovers from) does not end the test.
        const double peak = rec.peak_stress;
        const double peak_strain = rec.samples[rec.peak_index].axial_strain;
        if (peak > 0.0 && s.axial_stress < config.loading.stop_fraction_of_peak * peak &&
            s.axial_strain > (1.0 + config.loading.stop_strain_beyond_peak) * peak_strain)
            rec.stop_reason = fmt::format(
                "stress fell below {} x peak, {} x peak strain past the peak",
                config.loading.stop_fraction_of_peak, config.loading.stop_strain_beyond_peak);
        else if (s.axial_strain >= config.loading.max_strain)
            rec.stop_reason = "axial strain reached loading.max_strain";
        else if (checkpoint_due())
            write_checkpoint_now();
    }
    progress.finish();
    if (stop_signal != 0)
        throw_if_unhealthy(sim, limits); // never checkpoint a state that went bad
    // At the end (the final state) or on a stop request (the state of this step).
    write_checkpoint_now();
    const double wall_seconds = rec.wall_seconds + seconds_since(session_start);

    PlatenTestRun run;
    run.samples = rec.samples;
    run.peak_index = rec.peak_index;
    run.stop_reason = stop_signal != 0
                          ? fmt::format("interrupted by {} at step {}",
                                        stop_signal_name(stop_signal), sim.step_count())
                          : rec.stop_reason;
    ScenarioResult& r = run.result;
    r.stop_signal = stop_signal;
    const PlatenSample& last = run.samples.back();
    double energy_tensile = 0.0, energy_shear = 0.0;
    for (const auto& c : sim.cracks())
        (c.mode == CrackMode::tensile ? energy_tensile : energy_shear) += c.energy;
    r.summary["scenario"] = scenario_name(config.scenario);
    r.summary["title"] = config.title;
    r.summary["hfdem_version"] = version_string;
    r.summary["particles"] = sim.particles().size();
    r.summary["bonds"] = sim.bonds().size();
    r.summary["porosity"] = rec.porosity;
    r.summary["steps"] = sim.step_count();
    r.summary["time_step_s"] = sim.time_step();
    r.summary["stable_time_step_s"] = rec.stable_time_step;
    r.summary["simulated_time_s"] = sim.time();
    r.summary["wall_time_s"] = wall_seconds;
    r.summary["threads"] = options.threads;
    // Of this session: a resumed run counts the steps it did itself.
    r.summary["particle_steps_per_s"] = static_cast<double>(sim.particles().size()) *
                                        static_cast<double>(sim.step_count() - session_first_step) /
                                        seconds_since(session_start);
    r.summary["density_scaling"] = config.time.density_scaling;
    r.summary["strain_rate_per_s"] = config.loading.strain_rate;
    r.summary["peak_platen_force_n"] = run.samples[run.peak_index].platen_force;
    r.summary["peak_axial_strain"] = run.samples[run.peak_index].axial_strain;
    r.summary["final_axial_strain"] = last.axial_strain;
    r.summary["cracks_tensile"] = last.cracks_tensile;
    r.summary["cracks_shear"] = last.cracks_shear;
    r.summary["crack_energy_tensile_j"] = energy_tensile;
    r.summary["crack_energy_shear_j"] = energy_shear;
    r.summary["neighbour_rebuilds"] = sim.neighbour_rebuilds();
    r.summary["stop_reason"] = run.stop_reason;
    r.summary["interrupted"] = stop_signal != 0;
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
    auto& s = run.result.summary;
    s["ucs_mpa"] = run.samples[run.peak_index].axial_stress / mpa;
    s["young_modulus_gpa"] = fit.valid ? nlohmann::ordered_json(fit.young_modulus / gpa)
                                       : nlohmann::ordered_json(nullptr);
    s["poisson_ratio"] =
        fit.valid ? nlohmann::ordered_json(fit.poisson_ratio) : nlohmann::ordered_json(nullptr);
    s["elastic_fit_range"] = {config.loading.elastic_fit_low, config.loading.elastic_fit_high};
    return std::move(run.result);
}

ScenarioResult run_brazilian(const CaseConfig& config, const RunOptions& options) {
    PlatenTestRun run = run_platen_test(config, options);
    // sigma_t = 2 F_peak / (pi d t) (section 12)
    const double diameter = config.packing.shape.diameter;
    const double force = run.samples[run.peak_index].platen_force;
    run.result.summary["tensile_strength_mpa"] =
        2.0 * force / (pi * diameter * config.rock.thickness) / mpa;
    return std::move(run.result);
}

} // namespace hfdem
