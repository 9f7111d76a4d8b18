#pragma once

#include "io/case_config.hpp"
#include "scenarios/scenario_result.hpp"

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

namespace hfdem {

// What `hfdem calibrate permeability` asks for (docs/calibration-tests.md, "Calibrating
// w0"): the zero-load aperture w0 (fluid.zero_load_aperture_m) that makes the
// permeability test give `target` (m^2) within `tolerance`, in at most `max_iterations`
// runs of the test.
struct PermeabilityCalibrationOptions {
    double target = 0.0;     // k_target, m^2
    double tolerance = 0.01; // converged when |k / k_target - 1| <= tolerance
    int max_iterations = 8;  // runs of the permeability test, the first one included
};

// One run of the permeability test in the iteration.
struct CalibrationIteration {
    double zero_load_aperture = 0.0; // w0 of the run, m
    double permeability = 0.0;       // k it gave, m^2
    double wall_time = 0.0;          // s
};

struct PermeabilityCalibration {
    std::vector<CalibrationIteration> iterations; // in order; the last is the final one
    bool converged = false;
    // The w0 the next run would use (the cube-root update of the last run): where a
    // calibration that did not converge would go on. Unset when no run completed.
    std::optional<double> next_zero_load_aperture;
    // The last run, complete, as the permeability scenario reported it (its summary
    // holds the final w0 and k); partial when interrupted (stop_signal != 0), and then
    // not in `iterations`.
    ScenarioResult last_run;
    int stop_signal = 0;
    double wall_time = 0.0; // s, all runs
};

// Checks a calibration request before anything runs: the case's scenario must be
// "permeability" (InputError naming the case file and the key `scenario`); the target
// must be positive and finite, the tolerance in (0, 1), max_iterations >= 1
// (InputError naming the command-line option).
void check_permeability_calibration(const CaseConfig& config,
                                    const PermeabilityCalibrationOptions& options);

// Runs the permeability test from the case's w0 and updates w0 <- w0 (k_target / k)^(1/3)
// until |k / k_target - 1| <= tolerance or max_iterations runs. The update is exact
// where every channel's aperture is proportional to w0 (E15: w = w0 F0 / (F + F0), the
// forces being independent of w0); where pairs are open (E16: w = w0 + gap) it
// under-corrects and the iteration approaches the target monotonically. No I/O:
// `on_iteration` (if set) is called after each completed run, for progress lines.
// Checks the request first (check_permeability_calibration); throws SimulationError
// when a run gives a non-positive or non-finite k (w0 cannot be scaled from it).
// Runs of the test are quiet; `run` gives the threads and the stop request.
PermeabilityCalibration
calibrate_permeability(const CaseConfig& config, const PermeabilityCalibrationOptions& options,
                       const RunOptions& run,
                       const std::function<void(const CalibrationIteration&)>& on_iteration = {});

// calibration.json: target_m2, w0_m and permeability_m2 (of the last completed run;
// null when none completed), iterations [{w0_m, permeability_m2, wall_time_s}],
// converged, then tolerance, max_iterations, next_w0_m, interrupted, wall_time_s.
nlohmann::ordered_json calibration_summary(const PermeabilityCalibration& calibration,
                                           const PermeabilityCalibrationOptions& options);

} // namespace hfdem
