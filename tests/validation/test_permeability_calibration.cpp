// Calibrating w0 against a target permeability (docs/calibration-tests.md, "Calibrating
// w0"): the iteration, and `hfdem calibrate permeability` as a user meets it.
#include "../support/quiet_run.hpp"
#include "../support/run_hfdem.hpp"
#include "../support/scratch_directory.hpp"
#include "../support/text_files.hpp"
#include "../support/tiny_cases.hpp"
#include "core/error.hpp"
#include "io/case_config.hpp"
#include "scenarios/permeability_calibration.hpp"
#include "scenarios/permeability_test.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

namespace fs = std::filesystem;

namespace {

using hfdem::test::Outcome;
using hfdem::test::run_hfdem;

// 40 x 20 mm, r 0.5-1.0 mm (about 400 particles), unconfined, flow from left to right,
// the coupled settling phase skipped: a run takes a fraction of a second. Unloaded and
// unconfined, every bond is at zero force, so every channel (one per bond) has the
// aperture w0 (E15 at F = 0) and k ~ w0^3 exactly (E14).
constexpr double case_w0 = 5.0e-7; // m
const std::string small_permeability_case = R"(scenario = "permeability"
[specimen]
outline = "rectangle"
width_mm = 40.0
height_mm = 20.0
radius_min_mm = 0.5
radius_max_mm = 1.0
seed = 1
[fluid]
zero_load_aperture_m = 5.0e-7
[fluid.boundary]
left = "fixed_pressure"
left_pressure_mpa = 0.2
right = "fixed_pressure"
right_pressure_mpa = 0.1
bottom = "no_flow"
top = "no_flow"
[permeability]
settle_max_steps = 0
)";

fs::path scratch(const std::string& name) {
    return hfdem::test::scratch_directory("calibrate", name);
}

using hfdem::test::quiet_run;
using hfdem::test::write;

double permeability_of(const hfdem::CaseConfig& config) {
    return hfdem::run_permeability(config, quiet_run()).summary["permeability_m2"].get<double>();
}

} // namespace

TEST(PermeabilityCalibration, DoublingTheTargetScalesW0ByTheCubeRootOfTwo) {
    const hfdem::CaseConfig config =
        hfdem::parse_case_text(small_permeability_case, "small-permeability.toml");
    ASSERT_EQ(config.fluid.channel.zero_load_aperture, case_w0);
    const double k0 = permeability_of(config);
    ASSERT_GT(k0, 0.0);

    hfdem::PermeabilityCalibrationOptions options;
    options.target = 2.0 * k0;
    options.tolerance = 0.01;
    options.max_iterations = 8;
    int reported = 0;
    const hfdem::PermeabilityCalibration result = hfdem::calibrate_permeability(
        config, options, quiet_run(), [&](const hfdem::CalibrationIteration&) { ++reported; });

    ASSERT_TRUE(result.converged);
    // The first run is the case as written; with k ~ w0^3 the cube-root update is exact,
    // so the second run lands on the target up to the steady-state tolerance (1e-4 of Q),
    // far inside 1 %.
    ASSERT_EQ(result.iterations.size(), 2u);
    EXPECT_EQ(reported, 2);
    EXPECT_EQ(result.iterations[0].zero_load_aperture, case_w0);
    EXPECT_EQ(result.iterations[0].permeability, k0); // a seeded run is deterministic
    const hfdem::CalibrationIteration& last = result.iterations.back();
    EXPECT_LE(std::abs(last.permeability / options.target - 1.0), options.tolerance);
    // k ~ w0^3: |k / target - 1| <= tol puts w0 within (1 + tol)^(1/3) - 1 (0.33 %) of
    // w0 2^(1/3).
    const double expected_w0 = case_w0 * std::cbrt(2.0);
    EXPECT_NEAR(last.zero_load_aperture / expected_w0, 1.0,
                std::cbrt(1.0 + options.tolerance) - 1.0);
    // The final run's own report is that of the calibrated case.
    EXPECT_EQ(result.last_run.summary["zero_load_aperture_m"].get<double>(),
              last.zero_load_aperture);
    EXPECT_EQ(result.last_run.summary["permeability_m2"].get<double>(), last.permeability);
}

TEST(PermeabilityCalibration, StopsUnconvergedAtTheIterationLimitWithTheNextEstimate) {
    const hfdem::CaseConfig config =
        hfdem::parse_case_text(small_permeability_case, "small-permeability.toml");
    const double k0 = permeability_of(config);
    hfdem::PermeabilityCalibrationOptions options;
    options.target = 2.0 * k0;
    options.max_iterations = 1;
    const hfdem::PermeabilityCalibration result =
        hfdem::calibrate_permeability(config, options, quiet_run());
    EXPECT_FALSE(result.converged);
    ASSERT_EQ(result.iterations.size(), 1u);
    ASSERT_TRUE(result.next_zero_load_aperture.has_value());
    EXPECT_DOUBLE_EQ(*result.next_zero_load_aperture, case_w0 * std::cbrt(2.0));
}

TEST(PermeabilityCalibration, RefusesAnotherScenarioAndABadTarget) {
    const hfdem::CaseConfig ucs = hfdem::parse_case_text(hfdem::test::tiny_ucs, "tiny-ucs.toml");
    hfdem::PermeabilityCalibrationOptions options;
    options.target = 1e-17;
    try {
        hfdem::check_permeability_calibration(ucs, options);
        FAIL() << "a ucs case was accepted";
    } catch (const hfdem::InputError& e) {
        ASSERT_EQ(e.issues().size(), 1u);
        EXPECT_EQ(e.issues()[0].file, "tiny-ucs.toml");
        EXPECT_EQ(e.issues()[0].key, "scenario");
    }
    const hfdem::CaseConfig permeability =
        hfdem::parse_case_text(small_permeability_case, "small-permeability.toml");
    for (double target : {0.0, -1e-17, std::nan(""), std::numeric_limits<double>::infinity()}) {
        options.target = target;
        EXPECT_THROW(hfdem::check_permeability_calibration(permeability, options),
                     hfdem::InputError)
            << target;
    }
}

TEST(CalibrateCli, WritesCalibrationJsonAndPrintsTheFinalW0) {
    const fs::path dir = scratch("out");
    write(dir / "case.toml", small_permeability_case);
    const Outcome o = run_hfdem("calibrate permeability " + (dir / "case.toml").string() +
                                " --target-m2 1e-17 --out " + (dir / "out").string());
    ASSERT_EQ(o.exit_code, 0) << o.output;
    EXPECT_NE(o.output.find("[calibrate] 1/8: w0 = 5e-07 m"), std::string::npos) << o.output;

    nlohmann::json calibration;
    std::ifstream(dir / "out" / "calibration.json") >> calibration;
    for (const char* key : {"target_m2", "w0_m", "permeability_m2", "iterations", "converged"})
        EXPECT_TRUE(calibration.contains(key)) << key;
    EXPECT_EQ(calibration["target_m2"].get<double>(), 1e-17);
    EXPECT_TRUE(calibration["converged"].get<bool>());
    const auto& iterations = calibration["iterations"];
    ASSERT_TRUE(iterations.is_array());
    ASSERT_GE(iterations.size(), 1u);
    EXPECT_EQ(iterations[0]["w0_m"].get<double>(), case_w0);
    EXPECT_EQ(iterations.back()["w0_m"], calibration["w0_m"]);
    EXPECT_EQ(iterations.back()["permeability_m2"], calibration["permeability_m2"]);
    const double w0 = calibration["w0_m"].get<double>();
    EXPECT_LE(std::abs(calibration["permeability_m2"].get<double>() / 1e-17 - 1.0), 0.01);

    // The final run's normal outputs, of the calibrated w0.
    for (const char* name :
         {"summary.json", "timeseries.csv", "cracks.csv", "particles.csv", "bonds.csv"})
        EXPECT_TRUE(fs::exists(dir / "out" / name)) << name;
    nlohmann::json summary;
    std::ifstream(dir / "out" / "summary.json") >> summary;
    EXPECT_EQ(summary["zero_load_aperture_m"].get<double>(), w0);

    // stdout: the line to paste into the case file, to 6 significant digits.
    const auto at = o.output.find("w0_m = ");
    ASSERT_NE(at, std::string::npos) << o.output;
    EXPECT_NEAR(std::stod(o.output.substr(at + 7)) / w0, 1.0, 5e-6);
}

TEST(CalibrateCli, NotConvergingExits3) {
    const fs::path dir = scratch("limit");
    write(dir / "case.toml", small_permeability_case);
    const Outcome o = run_hfdem("calibrate permeability " + (dir / "case.toml").string() +
                                " --target-m2 1e-17 --max-iterations 1 --quiet");
    EXPECT_EQ(o.exit_code, 3) << o.output;
    EXPECT_NE(o.output.find("not converged"), std::string::npos) << o.output;
    EXPECT_EQ(o.output.find("w0_m = "), std::string::npos) << o.output;
}

TEST(CalibrateCli, RefusesAUcsCaseWithExit2AndWritesNothing) {
    const fs::path dir = scratch("ucs");
    write(dir / "ucs.toml", hfdem::test::tiny_ucs);
    const Outcome o = run_hfdem("calibrate permeability " + (dir / "ucs.toml").string() +
                                " --target-m2 1e-17 --out " + (dir / "out").string());
    EXPECT_EQ(o.exit_code, 2) << o.output;
    EXPECT_NE(o.output.find((dir / "ucs.toml").string()), std::string::npos) << o.output;
    EXPECT_NE(o.output.find("key 'scenario'"), std::string::npos) << o.output;
    EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(CalibrateCli, RefusesANonPositiveTargetWithExit2) {
    const fs::path dir = scratch("target");
    write(dir / "case.toml", small_permeability_case);
    for (const char* target : {"0", "-1e-17", "inf"}) {
        const Outcome o = run_hfdem("calibrate permeability " + (dir / "case.toml").string() +
                                    " --target-m2 " + target);
        EXPECT_EQ(o.exit_code, 2) << target << ": " << o.output;
        EXPECT_NE(o.output.find("--target-m2"), std::string::npos) << o.output;
    }
}
