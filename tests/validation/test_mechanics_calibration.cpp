// Calibrating E_p, alpha, sigma_c and tau_c against target E, nu, UCS and sigma_t
// (docs/calibration.md): a round trip on a small specimen, and `hfdem calibrate
// mechanics` as a user meets it (errors, exit code 3, calibration.json, the [rock] table).
#include "../support/quiet_run.hpp"
#include "../support/run_hfdem.hpp"
#include "../support/scratch_directory.hpp"
#include "../support/text_files.hpp"
#include "../support/tiny_cases.hpp"
#include "core/constants.hpp"
#include "core/error.hpp"
#include "io/case_config.hpp"
#include "scenarios/mechanics_calibration.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <string>

namespace fs = std::filesystem;

namespace {

using hfdem::test::Outcome;
using hfdem::test::run_hfdem;

// 24 x 48 mm, r 0.5-1.0 mm (574 particles; its Brazilian disc 24 mm, 223), masses
// scaled by 25: a UCS test takes a fraction of a second. The rock keys are the start
// of the calibration (model A's). At a scaling of 100 the small disc is loaded
// dynamically (sigma_t 15.3 MPa against 10.8 at 25, the parameters of the round trip
// below), its strength then hardly depends on sigma_c, and the round trip finds another
// parameter set that meets the targets (sigma_c 2.4 times the known one).
const std::string small_ucs_case = R"(scenario = "ucs"
[specimen]
outline = "rectangle"
width_mm = 24.0
height_mm = 48.0
radius_min_mm = 0.5
radius_max_mm = 1.0
[rock]
young_modulus_gpa = 66
stiffness_ratio = 0.55
tensile_strength_mpa = 15.8
shear_strength_mpa = 157.5
[time]
density_scaling = 25.0
[loading]
strain_rate_per_s = 3.0
[output]
interval_steps = 100
)";

fs::path scratch(const std::string& name) {
    return hfdem::test::scratch_directory("calibrate-mechanics", name);
}

using hfdem::test::quiet_run;
using hfdem::test::write;

std::string targets_arguments(double e_gpa, double nu, double ucs_mpa, double sigma_t_mpa) {
    return " --target-young-modulus-gpa " + std::to_string(e_gpa) + " --target-poisson-ratio " +
           std::to_string(nu) + " --target-ucs-mpa " + std::to_string(ucs_mpa) +
           " --target-tensile-strength-mpa " + std::to_string(sigma_t_mpa);
}

} // namespace

TEST(MechanicsCalibration, BrazilianCaseIsTheUcsCaseOnADiscOfItsWidth) {
    const hfdem::CaseConfig ucs = hfdem::parse_case_text(small_ucs_case, "small-ucs.toml");
    const hfdem::CaseConfig disc = hfdem::brazilian_case_of(ucs);
    EXPECT_EQ(disc.scenario, hfdem::ScenarioKind::brazilian);
    EXPECT_EQ(disc.packing.shape.outline, hfdem::SpecimenShape::Outline::disc);
    EXPECT_EQ(disc.packing.shape.diameter, ucs.packing.shape.width);
    EXPECT_EQ(disc.packing.seed, ucs.packing.seed);
    EXPECT_EQ(disc.packing.radius_max, ucs.packing.radius_max);
    EXPECT_EQ(disc.rock.tensile_strength, ucs.rock.tensile_strength);
    EXPECT_EQ(disc.loading.strain_rate, ucs.loading.strain_rate);
    EXPECT_EQ(disc.time.density_scaling, ucs.time.density_scaling);
}

// Round trip: the targets are what the small specimen gives with a known parameter set;
// the calibration starts from other values (the case's) and must find a set that meets
// them, close to the known one.
TEST(MechanicsCalibration, RecoversTheParametersThatMadeTheTargets) {
    const hfdem::CaseConfig ucs = hfdem::parse_case_text(small_ucs_case, "small-ucs.toml");
    const hfdem::MicroParameters known{50e9, 0.35, 20e6, 120e6};
    hfdem::MechanicsCalibrationOptions probe;
    probe.targets = {1e9, 0.2, 1e8, 1e7}; // any: one point is run and read
    probe.search_scale = 1.0;
    probe.max_runs = 2;
    const hfdem::MechanicsCalibration forward =
        hfdem::calibrate_mechanics(hfdem::with_parameters(ucs, known), probe, quiet_run());
    ASSERT_EQ(forward.points.size(), 1u);
    const hfdem::MechanicsResponse& made = forward.points[0].estimate;
    ASSERT_TRUE(made.young_modulus && made.poisson_ratio && made.ucs && made.tensile_strength);

    hfdem::MechanicsCalibrationOptions options;
    options.targets = {*made.young_modulus, *made.poisson_ratio, *made.ucs, *made.tensile_strength};
    options.tolerance = 0.02;
    options.max_runs = 24;
    options.search_scale = 1.0; // the specimen is the smallest that reads the properties
    int reported = 0;
    const hfdem::MechanicsCalibration result = hfdem::calibrate_mechanics(
        ucs, options, quiet_run(), [&](const hfdem::MechanicsRun&) { ++reported; });
    ASSERT_TRUE(result.converged) << result.runs.size() << " runs";
    EXPECT_EQ(reported, static_cast<int>(result.runs.size()));
    ASSERT_TRUE(result.best.has_value());
    EXPECT_EQ(*result.best, result.points.size() - 1);
    const hfdem::MechanicsPoint& best = result.points.back();
    EXPECT_TRUE(best.ucs_at_full_size);
    EXPECT_NEAR(*best.estimate.young_modulus / *made.young_modulus, 1.0, options.tolerance);
    EXPECT_NEAR(*best.estimate.poisson_ratio / *made.poisson_ratio, 1.0, options.tolerance);
    EXPECT_NEAR(*best.estimate.ucs / *made.ucs, 1.0, options.tolerance);
    EXPECT_NEAR(*best.estimate.tensile_strength / *made.tensile_strength, 1.0, options.tolerance);
    // The parameters: E_p and alpha are fixed by E and nu alone (2 % of nu is about 3 % of
    // alpha here); sigma_t and the UCS each depend on both strengths, and on 223 and 574
    // particles one bond more or less moves them by a few per cent, so the strengths come
    // back within 10 %.
    const hfdem::MicroParameters& fitted = best.parameters;
    EXPECT_NEAR(fitted.young_modulus / known.young_modulus, 1.0, 0.05);
    EXPECT_NEAR(fitted.stiffness_ratio / known.stiffness_ratio, 1.0, 0.05);
    EXPECT_NEAR(fitted.tensile_strength / known.tensile_strength, 1.0, 0.10);
    EXPECT_NEAR(fitted.shear_strength / known.shear_strength, 1.0, 0.10);
    // The start was elsewhere: the iteration moved every parameter.
    const hfdem::MicroParameters start = hfdem::parameters_of(ucs);
    EXPECT_GT(std::abs(start.young_modulus / known.young_modulus - 1.0), 0.2);
    EXPECT_GT(std::abs(start.stiffness_ratio / known.stiffness_ratio - 1.0), 0.2);
    EXPECT_GT(std::abs(start.tensile_strength / known.tensile_strength - 1.0), 0.2);
    EXPECT_GT(std::abs(start.shear_strength / known.shear_strength - 1.0), 0.2);
}

TEST(MechanicsCalibration, RefusesAnotherScenarioAndBadTargets) {
    const hfdem::CaseConfig disc =
        hfdem::parse_case_text(hfdem::test::tiny_brazilian, "tiny-brazilian.toml");
    hfdem::MechanicsCalibrationOptions options;
    options.targets = {70e9, 0.25, 200e6, 10e6};
    try {
        hfdem::check_mechanics_calibration(disc, options);
        FAIL() << "a brazilian case was accepted";
    } catch (const hfdem::InputError& e) {
        ASSERT_EQ(e.issues().size(), 1u);
        EXPECT_EQ(e.issues()[0].file, "tiny-brazilian.toml");
        EXPECT_EQ(e.issues()[0].key, "scenario");
    }
    const hfdem::CaseConfig ucs = hfdem::parse_case_text(small_ucs_case, "small-ucs.toml");
    EXPECT_NO_THROW(hfdem::check_mechanics_calibration(ucs, options));
    for (double nu : {0.0, -0.1, 1.0, std::nan("")}) {
        options.targets.poisson_ratio = nu;
        EXPECT_THROW(hfdem::check_mechanics_calibration(ucs, options), hfdem::InputError) << nu;
    }
    options.targets.poisson_ratio = 0.25;
    options.targets.ucs = -200e6;
    options.min_stiffness_ratio = 0.0;
    try {
        hfdem::check_mechanics_calibration(ucs, options);
        FAIL() << "a negative UCS and alpha >= 0 were accepted";
    } catch (const hfdem::InputError& e) {
        ASSERT_EQ(e.issues().size(), 2u);
        EXPECT_EQ(e.issues()[0].file, "--target-ucs-mpa");
        EXPECT_NE(e.issues()[0].message.find("got -200"), std::string::npos);
        EXPECT_EQ(e.issues()[1].file, "--stiffness-ratio-range");
    }
}

TEST(CalibrateMechanicsCli, RefusesMissingAndNegativeTargetsAndAnotherScenarioWithExit2) {
    const fs::path dir = scratch("errors");
    write(dir / "ucs.toml", small_ucs_case);
    write(dir / "disc.toml", hfdem::test::tiny_brazilian);
    const std::string ucs = (dir / "ucs.toml").string();

    Outcome o = run_hfdem("calibrate mechanics " + ucs +
                          " --target-young-modulus-gpa 70 --target-poisson-ratio 0.25 "
                          "--target-tensile-strength-mpa 10 --out " +
                          (dir / "out").string());
    EXPECT_EQ(o.exit_code, 2) << o.output;
    EXPECT_NE(o.output.find("--target-ucs-mpa: missing"), std::string::npos) << o.output;
    EXPECT_FALSE(fs::exists(dir / "out"));

    o = run_hfdem("calibrate mechanics " + ucs + targets_arguments(70, 0.25, 200, -10));
    EXPECT_EQ(o.exit_code, 2) << o.output;
    EXPECT_NE(o.output.find("--target-tensile-strength-mpa: got -10, expected a positive"),
              std::string::npos)
        << o.output;

    o = run_hfdem("calibrate mechanics " + ucs + targets_arguments(70, 0.25, 200, 10) +
                  " --max-runs 0 --tolerance 2");
    EXPECT_EQ(o.exit_code, 2) << o.output;
    EXPECT_NE(o.output.find("--max-runs: got 0"), std::string::npos) << o.output;
    EXPECT_NE(o.output.find("--tolerance: got 2"), std::string::npos) << o.output;

    o = run_hfdem("calibrate mechanics " + (dir / "disc.toml").string() +
                  targets_arguments(70, 0.25, 200, 10) + " --out " + (dir / "out").string());
    EXPECT_EQ(o.exit_code, 2) << o.output;
    EXPECT_NE(o.output.find((dir / "disc.toml").string() + ": key 'scenario': got \"brazilian\""),
              std::string::npos)
        << o.output;
    EXPECT_FALSE(fs::exists(dir / "out"));
}

// One run allowed and a Poisson's ratio no alpha gives: not converged, exit 3, with
// calibration.json and the [rock] table of the best (here the only) point.
TEST(CalibrateMechanicsCli, NotConvergingExits3WithTheBestPointAndItsTable) {
    const fs::path dir = scratch("limit");
    write(dir / "ucs.toml", small_ucs_case);
    const Outcome o = run_hfdem("calibrate mechanics " + (dir / "ucs.toml").string() +
                                targets_arguments(70, 0.9, 200, 10) + " --max-runs 1 --out " +
                                (dir / "out").string());
    EXPECT_EQ(o.exit_code, 3) << o.output;
    EXPECT_NE(o.output.find("not converged in 1 runs"), std::string::npos) << o.output;
    EXPECT_NE(o.output.find("[calibrate] 1/1: ucs full (24 x 48 mm"), std::string::npos)
        << o.output;
    // The table to paste: the case's [rock] keys, the start values (no update was run).
    EXPECT_NE(o.output.find("[rock]\ndensity_kg_m3 = 2620.0\nyoung_modulus_gpa = 66.0\n"
                            "stiffness_ratio = 0.55\n"),
              std::string::npos)
        << o.output;
    EXPECT_NE(o.output.find("shear_strength_mpa = 157.5\n"), std::string::npos) << o.output;

    nlohmann::json c;
    std::ifstream(dir / "out" / "calibration.json") >> c;
    EXPECT_FALSE(c["converged"].get<bool>());
    EXPECT_EQ(c["targets"]["poisson_ratio"].get<double>(), 0.9);
    EXPECT_EQ(c["targets"]["ucs_mpa"].get<double>(), 200.0);
    ASSERT_EQ(c["runs"].size(), 1u);
    const auto& run = c["runs"][0];
    EXPECT_EQ(run["test"], "ucs");
    EXPECT_EQ(run["specimen"]["size"], "full");
    EXPECT_EQ(run["specimen"]["width_mm"].get<double>(), 24.0);
    EXPECT_EQ(run["specimen"]["particles"].get<int>(), 574);
    EXPECT_EQ(run["parameters"]["rock.young_modulus_gpa"].get<double>(), 66.0);
    EXPECT_EQ(run["parameters"]["rock.stiffness_ratio"].get<double>(), 0.55);
    EXPECT_GT(run["results"]["ucs_mpa"].get<double>(), 0.0);
    EXPECT_GT(run["wall_time_s"].get<double>(), 0.0);
    // The one run is a partial point (no Brazilian test): achieved has no sigma_t.
    EXPECT_EQ(c["achieved"]["ucs_mpa"], run["results"]["ucs_mpa"]);
    EXPECT_TRUE(c["achieved"]["tensile_strength_mpa"].is_null());
    EXPECT_EQ(c["parameters"]["rock.shear_strength_mpa"].get<double>(), 157.5);
    for (const char* key :
         {"young_modulus_gpa", "poisson_ratio", "ucs_mpa", "tensile_strength_mpa"})
        EXPECT_TRUE(c["reachable"].contains(key)) << key;
}

// The search size: the first point runs the UCS test at full and at search size (their
// ratios correct the search), and the Brazilian test on the full disc.
TEST(CalibrateMechanicsCli, SearchesOnTheScaledSpecimenAndMeasuresTheSizeRatios) {
    const fs::path dir = scratch("search");
    write(dir / "ucs.toml", small_ucs_case);
    const Outcome o =
        run_hfdem("calibrate mechanics " + (dir / "ucs.toml").string() +
                  targets_arguments(70, 0.25, 200, 10) +
                  " --max-runs 3 --search-scale 0.5 --quiet --out " + (dir / "out").string());
    EXPECT_EQ(o.exit_code, 3) << o.output;
    nlohmann::json c;
    std::ifstream(dir / "out" / "calibration.json") >> c;
    ASSERT_EQ(c["runs"].size(), 3u) << c.dump(1);
    EXPECT_EQ(c["runs"][0]["specimen"]["size"], "full");
    EXPECT_EQ(c["runs"][0]["specimen"]["height_mm"].get<double>(), 48.0);
    EXPECT_EQ(c["runs"][1]["specimen"]["size"], "search");
    EXPECT_EQ(c["runs"][1]["specimen"]["width_mm"].get<double>(), 12.0);
    EXPECT_EQ(c["runs"][1]["specimen"]["height_mm"].get<double>(), 24.0);
    EXPECT_EQ(c["runs"][2]["test"], "brazilian");
    EXPECT_EQ(c["runs"][2]["specimen"]["diameter_mm"].get<double>(), 24.0);
    const double full = c["runs"][0]["results"]["ucs_mpa"].get<double>();
    const double small = c["runs"][1]["results"]["ucs_mpa"].get<double>();
    EXPECT_DOUBLE_EQ(c["size_ratios"]["ucs"].get<double>(), full / small);
    // The first point's UCS values are the full-size ones.
    EXPECT_EQ(c["achieved"]["ucs_mpa"].get<double>(), full);
    EXPECT_TRUE(c["ucs_test_at_full_size"].get<bool>());
}
