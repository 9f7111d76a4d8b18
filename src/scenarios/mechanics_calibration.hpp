#pragma once

#include "io/case_config.hpp"
#include "scenarios/scenario_result.hpp"

#include <array>
#include <cstddef>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace hfdem {

// What `hfdem calibrate mechanics` asks for (docs/calibration.md): the particle modulus
// E_p, the stiffness ratio alpha = k_s / k_n and the bond strengths sigma_c, tau_c of a
// UCS case for which its UCS test and the Brazilian test of the same rock give the
// target E, nu, UCS and sigma_t within `tolerance`.
struct MechanicsTargets {
    double young_modulus = 0.0;    // E, Pa (UCS test)
    double poisson_ratio = 0.0;    // nu (UCS test)
    double ucs = 0.0;              // Pa
    double tensile_strength = 0.0; // sigma_t, Pa (Brazilian test)
};

// Which part of the UCS test's stress-strain curve E and nu are read from.
enum class ElasticReading {
    // The case's window (loading.elastic_fit_low/high) ended at the first bond failure:
    // E proportional to E_p, nu a function of alpha alone (docs/calibration.md).
    pre_crack,
    // The case's window as it is (10-50 % of the peak), as `hfdem run` reports E and nu;
    // bonds that break in it make nu depend on the strengths too.
    case_window,
};

struct MechanicsCalibrationOptions {
    MechanicsTargets targets;
    double tolerance = 0.05; // converged when every |measured / target - 1| <= tolerance
    int max_runs = 40;       // runs of a test (UCS or Brazilian, any size), all together
    // The UCS specimen of the search: the case's width and height x this (1: the search
    // runs at full size). The size effect is corrected by the ratio full / search measured
    // at the same parameters (first at the case's own, again at each confirmation), and
    // every result is confirmed at full size. The Brazilian disc is always full size.
    double search_scale = 0.5;
    // The interval the stiffness ratio is searched in (the schema only asks alpha > 0).
    double min_stiffness_ratio = 0.02;
    double max_stiffness_ratio = 2.0;
    ElasticReading elastic_reading = ElasticReading::pre_crack;
};

// The fitted micro-parameters, SI.
struct MicroParameters {
    double young_modulus = 0.0;    // E_p, Pa (rock.young_modulus_gpa)
    double stiffness_ratio = 0.0;  // alpha (rock.stiffness_ratio)
    double tensile_strength = 0.0; // sigma_c, Pa (rock.tensile_strength_mpa)
    double shear_strength = 0.0;   // tau_c, Pa (rock.shear_strength_mpa)
    bool operator==(const MicroParameters&) const = default;
};

// The measured macroscopic properties, in the order of MechanicsTargets; unset where a
// run did not measure one.
struct MechanicsResponse {
    std::optional<double> young_modulus, poisson_ratio, ucs, tensile_strength;
};

// The four targets by index, in the order of MechanicsTargets (and of the JSON).
inline constexpr std::array<const char*, 4> mechanics_target_keys = {
    "young_modulus_gpa", "poisson_ratio", "ucs_mpa", "tensile_strength_mpa"};

enum class CalibrationTest { ucs, brazilian };
enum class CalibrationSize { search, full };

// One run of a test.
struct MechanicsRun {
    CalibrationTest test = CalibrationTest::ucs;
    CalibrationSize size = CalibrationSize::full;
    SpecimenShape shape; // the specimen's outline and size
    std::size_t particles = 0;
    MicroParameters parameters;
    MechanicsResponse results; // UCS: E, nu, UCS; Brazilian: sigma_t
    // UCS: the window of E and nu, fractions of the peak stress (the case's elastic fit
    // ended at the first bond failure); and E, nu in the case's own window (10-50 %),
    // which `hfdem run` reports, where it had one.
    std::array<double, 2> elastic_window = {0.0, 0.0};
    std::optional<std::array<double, 2>> standard_fit;
    double wall_time = 0.0; // s
};

// One parameter point: its runs' results as full-size values (the UCS test's measured at
// full size, or at the search size times the size ratios).
struct MechanicsPoint {
    MicroParameters parameters;
    MechanicsResponse estimate;
    bool ucs_at_full_size = false; // the UCS values were measured at full size
};

struct MechanicsCalibration {
    std::vector<MechanicsRun> runs; // in the order they ran
    std::vector<MechanicsPoint> points;
    // The point reported: the converged one, else the one of smallest misfit (the largest
    // |measured / target - 1| over the targets, an unreachable target's counted from the
    // closest any point came); the last, partial point when none was complete; unset
    // when no run completed.
    std::optional<std::size_t> best;
    std::array<bool, 4> reachable = {true, true, true, true};
    std::array<bool, 4> within_tolerance = {false, false, false, false};
    bool converged = false;
    // Full-size / search-size UCS results at the same parameters (E, nu, UCS), from the
    // last point measured at both sizes; 1 without a search size.
    std::array<double, 3> size_ratios = {1.0, 1.0, 1.0};
    int stop_signal = 0;
    // The message of a run that failed (SimulationError: its health check); the
    // calibration stopped there. Empty when none did.
    std::string error;
    double wall_time = 0.0; // s
};

// Checks a calibration request before anything runs: the case's scenario must be "ucs"
// on a rectangle (InputError naming the case file and the key); the targets positive
// and finite, nu below 1, the tolerance in (0, 1), max_runs >= 1, search_scale in
// (0, 1], 0 < min_stiffness_ratio < max_stiffness_ratio (InputError naming the option).
void check_mechanics_calibration(const CaseConfig& ucs, const MechanicsCalibrationOptions& options);

// The Brazilian test of a UCS case's rock: the same case (rock, walls, loading, seed,
// numerics) with scenario "brazilian" and a disc whose diameter is the rectangle's width,
// as examples/calibration/brazilian-A.toml is to ucs-A.toml.
CaseConfig brazilian_case_of(const CaseConfig& ucs);

// The case with the four micro-parameters set.
CaseConfig with_parameters(const CaseConfig& config, const MicroParameters& parameters);
MicroParameters parameters_of(const CaseConfig& config);

// Runs the iteration of docs/calibration.md, "The iteration": at each parameter point the
// UCS test (search size) and the Brazilian test, the size ratios measured at the first
// point, each point within half the tolerance confirmed at full size; updates alpha
// (secant on nu), E_p (E proportional to E_p at fixed alpha), sigma_c (sigma_t
// proportional to sigma_c) and tau_c (secant on the UCS), each rounded to 4 significant
// digits. No I/O: `on_run` (if set) is called after each completed run, in order. Runs
// are quiet; `run` gives the threads (with 2 or more, the runs of a point run at the
// same time, each with its share) and the stop request.
MechanicsCalibration
calibrate_mechanics(const CaseConfig& ucs, const MechanicsCalibrationOptions& options,
                    const RunOptions& run,
                    const std::function<void(const MechanicsRun&)>& on_run = {});

// calibration.json: targets, achieved, parameters (the fitted rock keys),
// ucs_test_at_full_size (of achieved), converged,
// reachable and within_tolerance (per target), runs, then tolerance, max_runs,
// search_scale, stiffness_ratio_range, elastic_reading, size_ratios, interrupted, error,
// wall_time_s.
// The parameters under their key names in `ucs`, the case calibrated.
nlohmann::ordered_json mechanics_calibration_summary(const CaseConfig& ucs,
                                                     const MechanicsCalibration& calibration,
                                                     const MechanicsCalibrationOptions& options);

// The fitted parameters of `calibration` (the best point) as the case's [rock] table,
// every key of the table, ready to paste; the case's own values when no point completed.
std::string fitted_rock_table(const CaseConfig& ucs, const MechanicsCalibration& calibration);

// One line per run for stderr: test, size, parameters, results, wall time.
std::string describe_run(const MechanicsRun& run);

} // namespace hfdem
