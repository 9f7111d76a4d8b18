#include "scenarios/platen_test.hpp"

#include "core/constants.hpp"
#include "core/error.hpp"
#include "hfdem/version.hpp"
#include "scenarios/specimen_setup.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <iostream>
#include <iterator>
#include <omp.h>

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

PlatenTestRun run_platen_test(const CaseConfig& config, const RunOptions& options) {
    const auto wall_start = std::chrono::steady_clock::now();
    omp_set_num_threads(options.threads);
    // Platens only: bottom fixed, top moving; no side walls (no confinement).
    Specimen specimen = build_specimen(config, {false, false, true, true});
    Simulation& sim = *specimen.simulation;
    Wall& top = sim.walls()[WallSide::top];
    Wall& bottom = sim.walls()[WallSide::bottom];
    const double height0 = top.position - bottom.position;
    top.control = WallControl::velocity;
    top.inward_velocity = config.loading.strain_rate * height0;
    bottom.control = WallControl::fixed;

    const Particles& p = sim.particles();
    const LateralGauge gauge = make_gauge(p, 0.5 * config.packing.radius_min);
    const double width0 = gauge.width(p);
    double x_lo = 1e300, x_hi = -1e300;
    for (std::size_t k = 0; k < p.size(); ++k) {
        x_lo = std::min(x_lo, p.position[k].x - p.radius[k]);
        x_hi = std::max(x_hi, p.position[k].x + p.radius[k]);
    }
    const double loaded_width = x_hi - x_lo; // specimen width carrying the platen force
    const double thickness = config.rock.thickness;

    PlatenTestRun run;
    auto sample = [&]() {
        PlatenSample s;
        s.step = sim.step_count();
        s.time = sim.time();
        s.axial_strain = (height0 - (top.position - bottom.position)) / height0;
        s.lateral_strain = (gauge.width(p) - width0) / width0;
        s.platen_force = 0.5 * (top.normal_force + bottom.normal_force);
        s.axial_stress = s.platen_force / (loaded_width * thickness);
        for (const auto& c : sim.cracks())
            (c.mode == CrackMode::tensile ? s.cracks_tensile : s.cracks_shear)++;
        s.kinetic_energy = sim.kinetic_energy();
        s.intact_bonds = static_cast<std::int64_t>(sim.intact_bond_count());
        return s;
    };

    const std::int64_t interval = config.output.interval_steps;
    double peak = 0.0;
    auto last_progress = wall_start;
    run.samples.push_back(sample());
    while (true) {
        sim.run(interval);
        PlatenSample s = sample();
        if (!std::isfinite(s.axial_stress) || !std::isfinite(s.kinetic_energy))
            throw SimulationError(fmt::format(
                "non-finite state at step {} (stress {}, kinetic energy {}): the time step "
                "{:.3g} s is likely too large for the stiffness and damping",
                s.step, s.axial_stress, s.kinetic_energy, sim.time_step()));
        run.samples.push_back(s);
        if (s.axial_stress > peak) {
            peak = s.axial_stress;
            run.peak_index = run.samples.size() - 1;
        }
        const auto now = std::chrono::steady_clock::now();
        if (!options.quiet && now - last_progress > std::chrono::seconds(5)) {
            last_progress = now;
            std::cerr << fmt::format("[{}] step {} strain {:.4f} % stress {:.2f} MPa (peak "
                                     "{:.2f}) cracks {}+{}\n",
                                     scenario_name(config.scenario), s.step, 100.0 * s.axial_strain,
                                     s.axial_stress / mpa, peak / mpa, s.cracks_tensile,
                                     s.cracks_shear);
        }
        // Post-peak: the stress is below the fraction of the peak AND the platen has gone
        // on past the peak strain, so a local break at a platen contact (a dip the
        // specimen recovers from) does not end the test.
        const double peak_strain = run.samples[run.peak_index].axial_strain;
        if (peak > 0.0 && s.axial_stress < config.loading.stop_fraction_of_peak * peak &&
            s.axial_strain > (1.0 + config.loading.stop_strain_beyond_peak) * peak_strain) {
            run.stop_reason = fmt::format(
                "stress fell below {} x peak, {} x peak strain past the peak",
                config.loading.stop_fraction_of_peak, config.loading.stop_strain_beyond_peak);
            break;
        }
        if (s.axial_strain >= config.loading.max_strain) {
            run.stop_reason = "axial strain reached loading.max_strain";
            break;
        }
    }
    const double wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

    ScenarioResult& r = run.result;
    const PlatenSample& last = run.samples.back();
    double energy_tensile = 0.0, energy_shear = 0.0;
    for (const auto& c : sim.cracks())
        (c.mode == CrackMode::tensile ? energy_tensile : energy_shear) += c.energy;
    r.summary["scenario"] = scenario_name(config.scenario);
    r.summary["title"] = config.title;
    r.summary["hfdem_version"] = version_string;
    r.summary["particles"] = sim.particles().size();
    r.summary["bonds"] = sim.bonds().size();
    r.summary["porosity"] = specimen.packing.porosity;
    r.summary["steps"] = sim.step_count();
    r.summary["time_step_s"] = sim.time_step();
    r.summary["stable_time_step_s"] = specimen.stable_time_step;
    r.summary["simulated_time_s"] = sim.time();
    r.summary["wall_time_s"] = wall_seconds;
    r.summary["threads"] = options.threads;
    r.summary["particle_steps_per_s"] = static_cast<double>(sim.particles().size()) *
                                        static_cast<double>(sim.step_count()) / wall_seconds;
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
