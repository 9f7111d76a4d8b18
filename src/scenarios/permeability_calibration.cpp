#include "scenarios/permeability_calibration.hpp"

#include "core/error.hpp"
#include "scenarios/permeability_test.hpp"

#include <chrono>
#include <cmath>
#include <fmt/format.h>

namespace hfdem {

void check_permeability_calibration(const CaseConfig& config,
                                    const PermeabilityCalibrationOptions& options) {
    std::vector<InputIssue> issues;
    if (config.scenario != ScenarioKind::permeability)
        issues.push_back({config.source_file, 0, "scenario",
                          fmt::format("got \"{}\", expected \"permeability\": calibrate "
                                      "permeability runs the permeability test of the case",
                                      scenario_name(config.scenario))});
    if (!(std::isfinite(options.target) && options.target > 0.0))
        issues.push_back({"--target-m2", 0, "",
                          fmt::format("got {}, expected a positive, finite permeability (m^2)",
                                      options.target)});
    if (!(options.tolerance > 0.0 && options.tolerance < 1.0))
        issues.push_back({"--tolerance", 0, "",
                          fmt::format("got {}, expected 0 < value < 1 (relative error of k)",
                                      options.tolerance)});
    if (options.max_iterations < 1)
        issues.push_back({"--max-iterations", 0, "",
                          fmt::format("got {}, expected an integer >= 1", options.max_iterations)});
    if (!issues.empty())
        throw InputError(std::move(issues));
}

PermeabilityCalibration
calibrate_permeability(const CaseConfig& config, const PermeabilityCalibrationOptions& options,
                       const RunOptions& run,
                       const std::function<void(const CalibrationIteration&)>& on_iteration) {
    check_permeability_calibration(config, options);
    CaseConfig trial = config;
    RunOptions quiet_run = run;
    quiet_run.quiet = true; // the caller reports one line per iteration instead
    PermeabilityCalibration out;
    const auto begin = std::chrono::steady_clock::now();
    while (static_cast<int>(out.iterations.size()) < options.max_iterations) {
        const double w0 = trial.fluid.channel.zero_load_aperture;
        const auto start = std::chrono::steady_clock::now();
        out.last_run = run_permeability(trial, quiet_run);
        if ((out.stop_signal = out.last_run.stop_signal) != 0)
            break; // a partial k is no measurement: not an iteration
        const double k = out.last_run.summary["permeability_m2"].get<double>();
        if (!(std::isfinite(k) && k > 0.0))
            throw SimulationError(fmt::format(
                "calibrate permeability: the permeability test gave k = {} m^2 at w0 = {:.6g} "
                "m; w0 cannot be scaled from it",
                k, w0));
        const CalibrationIteration step{
            w0, k, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()};
        out.iterations.push_back(step);
        if (on_iteration)
            on_iteration(step);
        // k ~ w0^3 (E14 with E15 at forces that do not depend on w0): the cube root of
        // the misfit is the step in w0.
        out.next_zero_load_aperture = w0 * std::cbrt(options.target / k);
        if (std::abs(k / options.target - 1.0) <= options.tolerance) {
            out.converged = true;
            break;
        }
        trial.fluid.channel.zero_load_aperture = *out.next_zero_load_aperture;
    }
    out.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    return out;
}

nlohmann::ordered_json calibration_summary(const PermeabilityCalibration& calibration,
                                           const PermeabilityCalibrationOptions& options) {
    nlohmann::ordered_json s;
    s["target_m2"] = options.target;
    s["w0_m"] = nullptr;
    s["permeability_m2"] = nullptr;
    if (!calibration.iterations.empty()) {
        s["w0_m"] = calibration.iterations.back().zero_load_aperture;
        s["permeability_m2"] = calibration.iterations.back().permeability;
    }
    s["iterations"] = nlohmann::ordered_json::array();
    for (const CalibrationIteration& step : calibration.iterations)
        s["iterations"].push_back({{"w0_m", step.zero_load_aperture},
                                   {"permeability_m2", step.permeability},
                                   {"wall_time_s", step.wall_time}});
    s["converged"] = calibration.converged;
    s["tolerance"] = options.tolerance;
    s["max_iterations"] = options.max_iterations;
    s["next_w0_m"] = nullptr;
    if (calibration.next_zero_load_aperture)
        s["next_w0_m"] = *calibration.next_zero_load_aperture;
    s["interrupted"] = calibration.stop_signal != 0;
    s["wall_time_s"] = calibration.wall_time;
    return s;
}

} // namespace hfdem
