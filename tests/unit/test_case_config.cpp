// The case-file loader: SI conversion, defaults, every validation rule (one row
// each), several errors at once, suggestions, syntax errors, unreadable files, and
// the doc page generated from the schema.

#include "core/error.hpp"
#include "io/case_config.hpp"
#include "io/case_schema.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <set>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

using namespace hfdem;

namespace {

// Line numbers of this base file are used by the rows below:
//   1 scenario, 2 [specimen], 3 outline, 4 width_mm, 5 height_mm, 6 radius_min_mm,
//   7 radius_max_mm; anything appended starts at line 8 (inside [specimen]).
const std::string base_ucs = R"(scenario = "ucs"
[specimen]
outline = "rectangle"
width_mm = 50
height_mm = 100
radius_min_mm = 0.5
radius_max_mm = 2.5
)";

// 1 scenario, 2 [specimen], 3 outline, 4 diameter_mm, 5 radius_min_mm, 6 radius_max_mm.
const std::string base_brazilian = R"(scenario = "brazilian"
[specimen]
outline = "disc"
diameter_mm = 50
radius_min_mm = 0.5
radius_max_mm = 2.0
)";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    if (at == std::string::npos)
        throw std::logic_error("test setup: '" + from + "' not in the base file");
    return text.replace(at, from.size(), to);
}

std::vector<InputIssue> issues_of(const std::string& text) {
    try {
        parse_case_text(text, "case.toml");
    } catch (const InputError& error) {
        return error.issues();
    }
    return {};
}

std::string what_of(const std::string& text) {
    try {
        parse_case_text(text, "case.toml");
    } catch (const InputError& error) {
        return error.what();
    }
    return {};
}

std::string keys_of(const std::vector<InputIssue>& issues) {
    std::string out;
    for (const auto& issue : issues)
        out += issue.key + "@" + std::to_string(issue.line) + ": " + issue.message + "\n";
    return out;
}

std::filesystem::path temp_file(const std::string& name, const std::string& content) {
    const auto path = std::filesystem::temp_directory_path() /
                      ("hfdem_case_config_" + std::to_string(::getpid()) + "_" + name);
    std::ofstream(path, std::ios::binary) << content;
    return path;
}

} // namespace

// ---------------------------------------------------------------------------------
// Valid files
// ---------------------------------------------------------------------------------

TEST(CaseConfig, ValidFileLoadsWithSIValues) {
    const std::string text = R"(scenario = "ucs"
title = "UCS, model A"

[specimen]
outline = "rectangle"
width_mm = 50.0
height_mm = 100.0
borehole_diameter_mm = 4
radius_min_mm = 0.5
radius_max_mm = 2.5
seed = 42
contact_tolerance_mm = 2e-6

[rock]
density_kg_m3 = 2700
young_modulus_gpa = 66
stiffness_ratio = 0.7
friction = 0.6
poisson_ratio = 0.2
tensile_strength_mpa = 15.8
shear_strength_mpa = 157.5
thickness_m = 0.5

[wall]
young_modulus_gpa = 210
poisson_ratio = 0.28
friction = 0.1

[damping]
beta = 0.7

[loading]
strain_rate_per_s = 0.1
max_strain = 0.03
stop_fraction_of_peak = 0.6
elastic_fit_low = 0.2
elastic_fit_high = 0.4

[time]
safety_factor = 0.5
time_step_s = 2e-9
density_scaling = 100

[output]
interval_steps = 250

[numerics]
neighbour_skin_fraction = 0.25
servo_gain_fraction = 0.75
)";
    const CaseConfig c = parse_case_text(text, "ucs.toml");
    EXPECT_EQ(c.source_file, "ucs.toml");
    EXPECT_EQ(c.scenario, ScenarioKind::ucs);
    EXPECT_EQ(c.title, "UCS, model A");
    EXPECT_EQ(c.packing.shape.outline, SpecimenShape::Outline::rectangle);
    EXPECT_DOUBLE_EQ(c.packing.shape.width, 0.05);
    EXPECT_DOUBLE_EQ(c.packing.shape.height, 0.1);
    EXPECT_DOUBLE_EQ(c.packing.shape.borehole_diameter, 4e-3);
    EXPECT_EQ(c.packing.radius_min, 5e-4); // 0.5 mm / 1000 is exactly the literal
    EXPECT_DOUBLE_EQ(c.packing.radius_max, 2.5e-3);
    EXPECT_EQ(c.packing.seed, 42u);
    EXPECT_DOUBLE_EQ(c.packing.contact_tolerance, 2e-9);
    EXPECT_DOUBLE_EQ(c.rock.density, 2700.0);
    EXPECT_EQ(c.rock.young_modulus, 66e9);
    EXPECT_DOUBLE_EQ(c.rock.stiffness_ratio, 0.7);
    EXPECT_DOUBLE_EQ(c.rock.friction, 0.6);
    EXPECT_DOUBLE_EQ(c.rock.poisson_ratio, 0.2);
    EXPECT_DOUBLE_EQ(c.rock.tensile_strength, 15.8e6);
    EXPECT_DOUBLE_EQ(c.rock.shear_strength, 157.5e6);
    EXPECT_DOUBLE_EQ(c.rock.thickness, 0.5);
    EXPECT_DOUBLE_EQ(c.wall.young_modulus, 210e9);
    EXPECT_DOUBLE_EQ(c.wall.poisson_ratio, 0.28);
    EXPECT_DOUBLE_EQ(c.wall.friction, 0.1);
    EXPECT_DOUBLE_EQ(c.damping.beta, 0.7);
    EXPECT_DOUBLE_EQ(c.loading.strain_rate, 0.1);
    EXPECT_DOUBLE_EQ(c.loading.max_strain, 0.03);
    EXPECT_DOUBLE_EQ(c.loading.stop_fraction_of_peak, 0.6);
    EXPECT_DOUBLE_EQ(c.loading.elastic_fit_low, 0.2);
    EXPECT_DOUBLE_EQ(c.loading.elastic_fit_high, 0.4);
    EXPECT_DOUBLE_EQ(c.time.safety_factor, 0.5);
    ASSERT_TRUE(c.time.time_step.has_value());
    EXPECT_DOUBLE_EQ(*c.time.time_step, 2e-9);
    EXPECT_DOUBLE_EQ(c.time.density_scaling, 100.0);
    EXPECT_EQ(c.output.interval_steps, 250);
    EXPECT_DOUBLE_EQ(c.numerics.neighbour_skin_fraction, 0.25);
    EXPECT_DOUBLE_EQ(c.numerics.servo_gain_fraction, 0.75);
}

TEST(CaseConfig, DefaultsApplyToKeysLeftOut) {
    const CaseConfig c = parse_case_text(base_ucs, "case.toml");
    const CaseConfig d;
    EXPECT_EQ(c.title, "");
    EXPECT_EQ(c.packing.shape.borehole_diameter, 0.0);
    EXPECT_EQ(c.packing.seed, 1u);
    EXPECT_EQ(c.packing.contact_tolerance, 1e-6 / 1000.0); // 1e-6 mm as a file gives it
    EXPECT_EQ(c.rock.density, 2620.0);
    EXPECT_EQ(c.rock.young_modulus, 66e9);
    EXPECT_EQ(c.rock.stiffness_ratio, d.rock.stiffness_ratio);
    EXPECT_EQ(c.rock.friction, d.rock.friction);
    EXPECT_EQ(c.rock.poisson_ratio, d.rock.poisson_ratio);
    EXPECT_EQ(c.rock.tensile_strength, 15.8e6);
    EXPECT_EQ(c.rock.shear_strength, 157.5e6);
    EXPECT_EQ(c.rock.thickness, 1.0);
    EXPECT_EQ(c.wall.young_modulus, 200e9);
    EXPECT_EQ(c.wall.poisson_ratio, 0.3);
    EXPECT_EQ(c.wall.friction, 0.0);
    EXPECT_EQ(c.damping.beta, 1.0);
    EXPECT_EQ(c.loading.strain_rate, d.loading.strain_rate);
    EXPECT_EQ(c.loading.max_strain, d.loading.max_strain);
    EXPECT_EQ(c.loading.stop_fraction_of_peak, d.loading.stop_fraction_of_peak);
    EXPECT_EQ(c.loading.elastic_fit_low, d.loading.elastic_fit_low);
    EXPECT_EQ(c.loading.elastic_fit_high, d.loading.elastic_fit_high);
    EXPECT_EQ(c.time.safety_factor, 0.8);
    EXPECT_FALSE(c.time.time_step.has_value());
    EXPECT_EQ(c.time.density_scaling, 1.0);
    EXPECT_EQ(c.output.interval_steps, 1000);
    EXPECT_EQ(c.numerics.neighbour_skin_fraction, d.numerics.neighbour_skin_fraction);
    EXPECT_EQ(c.numerics.servo_gain_fraction, d.numerics.servo_gain_fraction);
}

TEST(CaseConfig, BrazilianDiscLoads) {
    const CaseConfig c = parse_case_text(base_brazilian, "disc.toml");
    EXPECT_EQ(c.scenario, ScenarioKind::brazilian);
    EXPECT_EQ(c.packing.shape.outline, SpecimenShape::Outline::disc);
    EXPECT_DOUBLE_EQ(c.packing.shape.diameter, 0.05);
    EXPECT_DOUBLE_EQ(c.packing.radius_max, 2e-3);
}

TEST(CaseConfig, IntegersAreAcceptedForNumbersAndInlineTablesWork) {
    const CaseConfig c = parse_case_text(base_ucs + "seed = 0\n[rock]\nfriction = 0\n"
                                                    "[wall]\nfriction = 0.0\n",
                                         "case.toml");
    EXPECT_EQ(c.rock.friction, 0.0);
    EXPECT_EQ(c.packing.seed, 0u);
    const CaseConfig inline_tables = parse_case_text(
        "scenario = \"ucs\"\nspecimen = { outline = \"rectangle\", width_mm = 50, height_mm = "
        "100, radius_min_mm = 0.5, radius_max_mm = 2.5 }\nrock.young_modulus_gpa = 84\n",
        "case.toml");
    EXPECT_EQ(inline_tables.rock.young_modulus, 84e9);
}

TEST(CaseConfig, ScenarioNames) {
    EXPECT_STREQ(scenario_name(ScenarioKind::ucs), "ucs");
    EXPECT_STREQ(scenario_name(ScenarioKind::brazilian), "brazilian");
}

TEST(CaseConfig, LoadsFromAFile) {
    const auto path = temp_file("ok.toml", base_ucs);
    const CaseConfig c = load_case_file(path.string());
    EXPECT_EQ(c.source_file, path.string());
    EXPECT_DOUBLE_EQ(c.packing.shape.height, 0.1);
    std::filesystem::remove(path);
}

// Every case file shipped under examples/ passes the loader.
TEST(CaseConfig, ShippedExamplesLoad) {
    const auto examples = std::filesystem::path(HFDEM_SOURCE_DIR) / "examples";
    if (!std::filesystem::exists(examples))
        GTEST_SKIP() << "no examples/ folder";
    int loaded = 0;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(examples)) {
        if (entry.path().extension() != ".toml")
            continue;
        try {
            load_case_file(entry.path().string());
            ++loaded;
        } catch (const InputError& error) {
            ADD_FAILURE() << error.what();
        }
    }
    EXPECT_GT(loaded, 0);
}

// ---------------------------------------------------------------------------------
// Bad files: one row per rule
// ---------------------------------------------------------------------------------

struct BadFile {
    const char* name;
    std::string text;
    std::string key;      // the key the issue names
    int line;             // its line; 0 for a missing key
    std::string fragment; // part of the message (the offending value, what was expected)
};

std::ostream& operator<<(std::ostream& out, const BadFile& row) {
    return out << row.name;
}

class CaseConfigBadFile : public testing::TestWithParam<BadFile> {};

TEST_P(CaseConfigBadFile, ReportsTheKeyLineAndValue) {
    const BadFile& row = GetParam();
    const auto issues = issues_of(row.text);
    ASSERT_EQ(issues.size(), 1u) << keys_of(issues);
    const InputIssue& issue = issues.front();
    EXPECT_EQ(issue.file, "case.toml");
    EXPECT_EQ(issue.key, row.key) << issue.message;
    EXPECT_EQ(issue.line, row.line) << issue.message;
    EXPECT_NE(issue.message.find(row.fragment), std::string::npos)
        << "message: " << issue.message << "\nexpected to contain: " << row.fragment;
    const std::string where =
        row.line > 0 ? "case.toml:" + std::to_string(row.line) + ": key '" + row.key + "'"
                     : "case.toml: key '" + row.key + "'";
    EXPECT_NE(format_issues(issues).find(where), std::string::npos) << format_issues(issues);
}

const std::string in_rock = base_ucs + "[rock]\n";       // rock keys start at line 9
const std::string in_wall = base_ucs + "[wall]\n";       // line 9
const std::string in_damping = base_ucs + "[damping]\n"; // line 9
const std::string in_loading = base_ucs + "[loading]\n"; // line 9
const std::string in_time = base_ucs + "[time]\n";       // line 9
const std::string in_output = base_ucs + "[output]\n";   // line 9
const std::string in_numerics = base_ucs + "[numerics]\n";

INSTANTIATE_TEST_SUITE_P(
    CaseConfig, CaseConfigBadFile,
    testing::Values(
        // Unknown keys and tables, with suggestions.
        BadFile{"UnknownKeyInTable", in_rock + "youngs_modulus_gpa = 66\n",
                "rock.youngs_modulus_gpa", 9, "did you mean 'young_modulus_gpa'?"},
        BadFile{"KeyWithoutUnitSuffix", in_rock + "density = 2620\n", "rock.density", 9,
                "did you mean 'density_kg_m3'?"},
        BadFile{"UnknownTable", base_ucs + "[rocks]\nfriction = 0.5\n", "rocks", 8,
                "unknown table 'rocks' at the top level; did you mean [rock]?"},
        BadFile{"KeyInTheWrongTable", in_rock + "beta = 1.0\n", "rock.beta", 9,
                "did you mean 'damping.beta'? ('beta' belongs in table [damping])"},
        BadFile{"TableKeyAtTopLevel", replaced(base_ucs, "[specimen]", "seed = 3\n[specimen]"),
                "seed", 2, "did you mean 'specimen.seed'? ('seed' belongs in table [specimen])"},
        BadFile{"UnknownKeyWithoutSuggestion", in_damping + "zzzz = 1\n", "damping.zzzz", 9,
                "valid here: beta"},
        BadFile{"UnknownSubTable", base_ucs + "[rock.extra]\nx = 1\n", "rock.extra", 8,
                "unknown table 'extra' in table [rock]"},
        BadFile{"ScalarWhereTableExpected",
                replaced(base_ucs, "[specimen]", "rock = 5\n[specimen]"), "rock", 2,
                "expected a table [rock], got the integer 5"},
        // Types.
        BadFile{"StringWhereNumberExpected",
                replaced(base_ucs, "width_mm = 50", "width_mm = \"50\""), "specimen.width_mm", 4,
                "expected a number (mm), got the string \"50\""},
        BadFile{"BooleanWhereNumberExpected", in_damping + "beta = true\n", "damping.beta", 9,
                "expected a number, got the boolean true"},
        BadFile{"ArrayWhereNumberExpected", in_rock + "friction = [0.5]\n", "rock.friction", 9,
                "got an array"},
        BadFile{"FloatWhereIntegerExpected", base_ucs + "seed = 1.5\n", "specimen.seed", 8,
                "expected an integer, got the float 1.5"},
        BadFile{"WholeFloatWhereIntegerExpected", in_output + "interval_steps = 100.0\n",
                "output.interval_steps", 9, "expected an integer (steps), got the float 100"},
        BadFile{"NumberWhereStringExpected",
                replaced(base_ucs, "outline = \"rectangle\"", "outline = 3"), "specimen.outline", 3,
                "expected one of \"rectangle\" or \"disc\", got the integer 3"},
        BadFile{"NumberWhereTitleExpected",
                replaced(base_ucs, "scenario = \"ucs\"", "scenario = \"ucs\"\ntitle = 1"), "title",
                2, "expected a string, got the integer 1"},
        BadFile{"UnknownChoice", replaced(base_ucs, "\"ucs\"", "\"triaxial\""), "scenario", 1,
                "got the string \"triaxial\", expected one of \"ucs\", \"brazilian\", "
                "\"permeability\" or \"hydrofrac\""},
        BadFile{"MisspeltChoice", replaced(base_ucs, "\"rectangle\"", "\"rectangel\""),
                "specimen.outline", 3, "did you mean \"rectangle\"?"},
        // Floats must be finite.
        BadFile{"NanIsRefused", in_rock + "young_modulus_gpa = nan\n", "rock.young_modulus_gpa", 9,
                "got nan, expected a finite number (GPa)"},
        BadFile{"InfIsRefused", in_rock + "friction = inf\n", "rock.friction", 9,
                "got inf, expected a finite number"},
        BadFile{"MinusInfIsRefused", in_time + "time_step_s = -inf\n", "time.time_step_s", 9,
                "got -inf, expected a finite number (s)"},
        // Ranges.
        BadFile{"NegativeYoungModulus", in_rock + "young_modulus_gpa = -66\n",
                "rock.young_modulus_gpa", 9, "got -66, expected 0.001 <= value <= 2000 (GPa)"},
        BadFile{"ZeroWallModulus", in_wall + "young_modulus_gpa = 0\n", "wall.young_modulus_gpa", 9,
                "got 0, expected 0.001 <= value <= 10000 (GPa)"},
        BadFile{"ZeroDensity", in_rock + "density_kg_m3 = 0\n", "rock.density_kg_m3", 9,
                "got 0, expected 100 <= value <= 30000 (kg/m^3)"},
        BadFile{"NegativeTensileStrength", in_rock + "tensile_strength_mpa = -1\n",
                "rock.tensile_strength_mpa", 9, "got -1, expected 0 < value <= 1e7 (MPa)"},
        BadFile{"ZeroShearStrength", in_rock + "shear_strength_mpa = 0\n",
                "rock.shear_strength_mpa", 9, "got 0, expected 0 < value <= 1e7 (MPa)"},
        BadFile{"ZeroThickness", in_rock + "thickness_m = 0\n", "rock.thickness_m", 9,
                "got 0, expected 0 < value <= 100 (m)"},
        BadFile{"ZeroStiffnessRatio", in_rock + "stiffness_ratio = 0\n", "rock.stiffness_ratio", 9,
                "got 0, expected 0 < value <= 10"},
        BadFile{"NegativeFriction", in_rock + "friction = -0.1\n", "rock.friction", 9,
                "got -0.1, expected 0 <= value <= 10"},
        BadFile{"NegativeWallFriction", in_wall + "friction = -1\n", "wall.friction", 9,
                "got -1, expected 0 <= value <= 10"},
        BadFile{"PoissonRatioOfOneHalf", in_rock + "poisson_ratio = 0.5\n", "rock.poisson_ratio", 9,
                "got 0.5, expected 0 <= value < 0.5"},
        BadFile{"NegativeWallPoissonRatio", in_wall + "poisson_ratio = -0.1\n",
                "wall.poisson_ratio", 9, "got -0.1, expected 0 <= value < 0.5"},
        BadFile{"ZeroWidth", replaced(base_ucs, "width_mm = 50", "width_mm = 0"),
                "specimen.width_mm", 4, "got 0, expected 0 < value <= 1e5 (mm)"},
        BadFile{"ZeroMinimumRadius", replaced(base_ucs, "radius_min_mm = 0.5", "radius_min_mm = 0"),
                "specimen.radius_min_mm", 6, "got 0, expected 0.001 <= value <= 1000 (mm)"},
        BadFile{"NegativeBorehole", base_ucs + "borehole_diameter_mm = -1\n",
                "specimen.borehole_diameter_mm", 8, "got -1, expected 0 <= value <= 10000 (mm)"},
        BadFile{"NegativeSeed", base_ucs + "seed = -1\n", "specimen.seed", 8,
                "got -1, expected value >= 0"},
        BadFile{"ZeroContactTolerance", base_ucs + "contact_tolerance_mm = 0\n",
                "specimen.contact_tolerance_mm", 8, "got 0, expected 0 < value <= 1 (mm)"},
        BadFile{"NegativeBeta", in_damping + "beta = -0.1\n", "damping.beta", 9,
                "got -0.1, expected 0 <= value <= 100"},
        BadFile{"ZeroSafetyFactor", in_time + "safety_factor = 0\n", "time.safety_factor", 9,
                "got 0, expected 0 < value <= 1"},
        BadFile{"SafetyFactorAboveOne", in_time + "safety_factor = 1.5\n", "time.safety_factor", 9,
                "got 1.5, expected 0 < value <= 1"},
        BadFile{"ZeroTimeStep", in_time + "time_step_s = 0\n", "time.time_step_s", 9,
                "got 0, expected 0 < value <= 0.01 (s)"},
        BadFile{"DensityScalingBelowOne", in_time + "density_scaling = 0.5\n",
                "time.density_scaling", 9, "got 0.5, expected 1 <= value <= 1e8"},
        // A unit slip: 84e9 written for 84 GPa is refused with the physical range and a hint.
        BadFile{"YoungModulusInPascals", in_rock + "young_modulus_gpa = 84e9\n",
                "rock.young_modulus_gpa", 9,
                "got 8.4e10, expected 0.001 <= value <= 2000 (GPa); that is about 1e7 times "
                "outside the physical range: is it in GPa?"},
        BadFile{"ZeroStrainRate", in_loading + "strain_rate_per_s = 0\n",
                "loading.strain_rate_per_s", 9, "got 0, expected 0 < value <= 10000 (1/s)"},
        BadFile{"MaxStrainOfOneHalf", in_loading + "max_strain = 0.5\n", "loading.max_strain", 9,
                "got 0.5, expected 0 < value < 0.5"},
        BadFile{"StopFractionOfOne", in_loading + "stop_fraction_of_peak = 1\n",
                "loading.stop_fraction_of_peak", 9, "got 1, expected 0 < value < 1"},
        BadFile{"NegativeElasticFitLow", in_loading + "elastic_fit_low = -0.1\n",
                "loading.elastic_fit_low", 9, "got -0.1, expected 0 <= value < 1"},
        BadFile{"ElasticFitHighOfOne", in_loading + "elastic_fit_high = 1\n",
                "loading.elastic_fit_high", 9, "got 1, expected 0 < value < 1"},
        BadFile{"ZeroIntervalSteps", in_output + "interval_steps = 0\n", "output.interval_steps", 9,
                "got 0, expected value >= 1 (steps)"},
        BadFile{"ZeroSkin", in_numerics + "neighbour_skin_fraction = 0\n",
                "numerics.neighbour_skin_fraction", 9, "got 0, expected 0 < value <= 2"},
        BadFile{"SkinAboveTwo", in_numerics + "neighbour_skin_fraction = 2.5\n",
                "numerics.neighbour_skin_fraction", 9, "got 2.5, expected 0 < value <= 2"},
        BadFile{"ServoGainAboveOne", in_numerics + "servo_gain_fraction = 1.5\n",
                "numerics.servo_gain_fraction", 9, "got 1.5, expected 0 < value <= 1"},
        // Consistency between keys.
        BadFile{"MinRadiusNotBelowMax",
                replaced(base_ucs, "radius_max_mm = 2.5", "radius_max_mm = 0.4"),
                "specimen.radius_min_mm", 6,
                "got radius_min_mm = 0.5, expected it below radius_max_mm = 0.4"},
        BadFile{"MaxRadiusTooLargeForSpecimen",
                replaced(base_ucs, "radius_max_mm = 2.5", "radius_max_mm = 5"),
                "specimen.radius_max_mm", 7,
                "got 5, expected less than a tenth of the smallest specimen dimension (50 mm)"},
        BadFile{"MaxRadiusTooLargeForDisc",
                replaced(base_brazilian, "radius_max_mm = 2.0", "radius_max_mm = 6"),
                "specimen.radius_max_mm", 6, "smallest specimen dimension (50 mm)"},
        BadFile{"BoreholeTooLarge", base_ucs + "borehole_diameter_mm = 25\n",
                "specimen.borehole_diameter_mm", 8,
                "got 25, expected less than half the smallest specimen dimension (50 mm)"},
        BadFile{"ElasticFitLowNotBelowHigh",
                in_loading + "elastic_fit_low = 0.6\nelastic_fit_high = 0.5\n",
                "loading.elastic_fit_low", 9, "got 0.6, expected it below elastic_fit_high = 0.5"},
        // The spectral step is the springs' limit, which the forward sweep does not keep.
        BadFile{"SpectralStepWithForwardSweep",
                in_damping + "sweep = \"forward\"\n[time]\nstep_estimate = \"spectral\"\n",
                "time.step_estimate", 11,
                "got \"spectral\" with damping.scheme = \"pairwise_implicit\" and damping.sweep = "
                "\"forward\", expected \"auto\" or \"row_sum\""},
        BadFile{"SpectralStepWithSemiImplicitDashpots",
                in_damping + "scheme = \"semi_implicit\"\n[time]\nstep_estimate = \"spectral\"\n",
                "time.step_estimate", 11,
                "got \"spectral\" with damping.scheme = \"semi_implicit\""},
        BadFile{"UcsNeedsRectangle", replaced(base_brazilian, "\"brazilian\"", "\"ucs\""),
                "specimen.outline", 3, "got \"disc\", expected \"rectangle\": scenario \"ucs\""},
        BadFile{"BrazilianNeedsDisc", replaced(base_ucs, "\"ucs\"", "\"brazilian\""),
                "specimen.outline", 3, "scenario \"brazilian\" needs a disc specimen"},
        BadFile{"WidthNotAllowedForDisc", base_brazilian + "width_mm = 50\n", "specimen.width_mm",
                7, "not allowed when specimen.outline = \"disc\""},
        BadFile{"DiameterNotAllowedForRectangle", base_ucs + "diameter_mm = 50\n",
                "specimen.diameter_mm", 8, "not allowed when specimen.outline = \"rectangle\""},
        BadFile{"DiscNeedsDiameter", replaced(base_brazilian, "diameter_mm = 50", "# no diameter"),
                "specimen.diameter_mm", 0,
                "missing key in table [specimen], required when specimen.outline = \"disc\""},
        BadFile{"RectangleNeedsHeight", replaced(base_ucs, "height_mm = 100", "# no height"),
                "specimen.height_mm", 0,
                "missing key in table [specimen], required when specimen.outline = \"rectangle\""},
        // Required keys.
        BadFile{"MissingScenario", replaced(base_ucs, "scenario = \"ucs\"", "title = \"x\""),
                "scenario", 0,
                "missing required key at the top level; expected one of \"ucs\", \"brazilian\", "
                "\"permeability\" or \"hydrofrac\""},
        BadFile{"MissingMaxRadius", replaced(base_ucs, "radius_max_mm = 2.5", ""),
                "specimen.radius_max_mm", 0,
                "missing required key in table [specimen]; expected a number (mm). Largest "
                "particle radius"}),
    [](const testing::TestParamInfo<BadFile>& info) { return std::string(info.param.name); });

// ---------------------------------------------------------------------------------
// Reporting
// ---------------------------------------------------------------------------------

TEST(CaseConfig, ReportsEveryProblemOfAFileAtOnce) {
    const std::string text = R"(scenario = "ucs"
[specimen]
outline = "rectangle"
width_mm = "fifty"
height_mm = 100
radius_min_mm = 0.5
[rock]
young_modulus_gpa = -1
poison_ratio = 0.2
[time]
safety_factor = 2
[output]
interval_steps = 1.5
)";
    const auto issues = issues_of(text);
    ASSERT_EQ(issues.size(), 6u) << keys_of(issues);
    // In file order, the missing key (no line) last.
    EXPECT_EQ(issues[0].key, "specimen.width_mm");
    EXPECT_EQ(issues[0].line, 4);
    EXPECT_EQ(issues[1].key, "rock.young_modulus_gpa");
    EXPECT_EQ(issues[1].line, 8);
    EXPECT_EQ(issues[2].key, "rock.poison_ratio");
    EXPECT_EQ(issues[2].line, 9);
    EXPECT_EQ(issues[3].key, "time.safety_factor");
    EXPECT_EQ(issues[3].line, 11);
    EXPECT_EQ(issues[4].key, "output.interval_steps");
    EXPECT_EQ(issues[4].line, 13);
    EXPECT_EQ(issues[5].key, "specimen.radius_max_mm");
    EXPECT_EQ(issues[5].line, 0);
    const std::string what = what_of(text);
    for (const auto& issue : issues)
        EXPECT_NE(what.find(issue.key), std::string::npos) << what;
}

TEST(CaseConfig, UnknownKeySuggestsTheNearestValidKey) {
    const auto issues = issues_of(in_rock + "tensile_strenght_mpa = 15.8\n");
    ASSERT_EQ(issues.size(), 1u) << keys_of(issues);
    EXPECT_EQ(issues[0].message, "unknown key 'tensile_strenght_mpa' in table [rock]; did you mean "
                                 "'tensile_strength_mpa'?");
    // A name that exists in two other tables names both.
    const auto both = issues_of(in_damping + "poisson_ratio = 0.2\n");
    ASSERT_EQ(both.size(), 1u) << keys_of(both);
    EXPECT_NE(both[0].message.find("'rock.poisson_ratio'"), std::string::npos) << both[0].message;
    EXPECT_NE(both[0].message.find("'wall.poisson_ratio'"), std::string::npos) << both[0].message;
}

TEST(CaseConfig, SyntaxErrorGivesTheLine) {
    const auto issues = issues_of("scenario = \"ucs\"\n[specimen\noutline = \"rectangle\"\n");
    ASSERT_EQ(issues.size(), 1u);
    EXPECT_EQ(issues[0].line, 2);
    EXPECT_EQ(issues[0].file, "case.toml");
    EXPECT_NE(issues[0].message.find("TOML syntax error at line 2"), std::string::npos)
        << issues[0].message;

    const auto unterminated = issues_of(base_ucs + "title = \"no end\n");
    ASSERT_EQ(unterminated.size(), 1u);
    EXPECT_EQ(unterminated[0].line, 8) << unterminated[0].message;

    const auto duplicate = issues_of(base_ucs + "width_mm = 60\n");
    ASSERT_EQ(duplicate.size(), 1u);
    EXPECT_EQ(duplicate[0].line, 8) << duplicate[0].message;
}

TEST(CaseConfig, MissingFileIsAClearError) {
    const std::string path = "/nonexistent/hfdem/case.toml";
    try {
        load_case_file(path);
        FAIL() << "expected InputError";
    } catch (const InputError& error) {
        ASSERT_EQ(error.issues().size(), 1u);
        EXPECT_EQ(error.issues()[0].file, path);
        EXPECT_NE(std::string(error.what()).find(path), std::string::npos);
        EXPECT_NE(std::string(error.what()).find("no such file"), std::string::npos);
    }
    try {
        load_case_file(std::filesystem::temp_directory_path().string());
        FAIL() << "expected InputError";
    } catch (const InputError& error) {
        EXPECT_NE(std::string(error.what()).find("directory"), std::string::npos);
    }
}

TEST(CaseConfig, EmptyFileReportsTheMissingRequiredKeys) {
    const auto path = temp_file("empty.toml", "");
    try {
        load_case_file(path.string());
        FAIL() << "expected InputError";
    } catch (const InputError& error) {
        std::set<std::string> keys;
        for (const auto& issue : error.issues()) {
            keys.insert(issue.key);
            EXPECT_EQ(issue.line, 0);
            EXPECT_EQ(issue.file, path.string());
            EXPECT_NE(issue.message.find("missing"), std::string::npos);
        }
        EXPECT_EQ(keys,
                  (std::set<std::string>{"scenario", "specimen.outline", "specimen.radius_min_mm",
                                         "specimen.radius_max_mm"}));
    }
    std::filesystem::remove(path);
}

TEST(CaseConfig, BinaryGarbageIsRefusedCleanly) {
    std::string garbage;
    for (int i = 0; i < 4096; ++i)
        garbage += static_cast<char>((i * 7919 + 13) % 256);
    garbage[100] = '\0';
    const auto path = temp_file("garbage.toml", garbage);
    try {
        load_case_file(path.string());
        FAIL() << "expected InputError";
    } catch (const InputError& error) {
        ASSERT_FALSE(error.issues().empty());
        EXPECT_EQ(error.issues()[0].file, path.string());
    }
    std::filesystem::remove(path);
    // Valid UTF-8 but not TOML, and a NUL inside an otherwise valid file.
    EXPECT_FALSE(issues_of("\xef\xbb\xbf{}{}{}[[[\n").empty());
    EXPECT_FALSE(issues_of(base_ucs + std::string("title = \"a\0b\"\n", 15)).empty());
}

// Deterministic byte mutations of a valid file: each is either loaded or refused
// with an InputError that has at least one issue; nothing else escapes.
TEST(CaseConfig, MutatedFilesLoadOrFailCleanly) {
    const std::string valid =
        base_ucs + "[rock]\nyoung_modulus_gpa = 66\n[time]\ntime_step_s = 2e-9\n";
    const std::string alphabet = "=[]\".#\n 0123456789e-+_abcxyz\x01\xff";
    std::uint64_t state = 12345;
    const auto next = [&state]() {
        state = state * 6364136223846793005ULL + 1442695040888963407ULL;
        return state >> 33;
    };
    int refused = 0;
    for (int trial = 0; trial < 500; ++trial) {
        std::string text = valid;
        const int edits = 1 + static_cast<int>(next() % 3);
        for (int e = 0; e < edits; ++e) {
            const std::size_t at = next() % text.size();
            const char c = alphabet[next() % alphabet.size()];
            switch (next() % 3) {
            case 0:
                text[at] = c;
                break;
            case 1:
                text.insert(text.begin() + static_cast<std::ptrdiff_t>(at), c);
                break;
            default:
                text.erase(at, 1);
                break;
            }
        }
        try {
            parse_case_text(text, "mutant.toml");
        } catch (const InputError& error) {
            ++refused;
            EXPECT_FALSE(error.issues().empty());
            for (const auto& issue : error.issues())
                EXPECT_FALSE(issue.message.empty());
        }
    }
    EXPECT_GT(refused, 250);
}

// ---------------------------------------------------------------------------------
// The schema itself
// ---------------------------------------------------------------------------------

TEST(CaseConfigSchema, IsWellFormed) {
    const auto& schema = case_schema();
    std::set<std::string> paths;
    for (const auto& key : schema.keys) {
        EXPECT_TRUE(paths.insert(key.path).second) << "duplicate " << key.path;
        EXPECT_NE(schema.find_table(key.table()), nullptr) << key.path << ": no table row";
        EXPECT_FALSE(key.doc.empty()) << key.path;
        EXPECT_TRUE(key.store && key.fetch) << key.path;
        EXPECT_EQ(key.kind == ValueKind::choice, !key.choices.empty()) << key.path;
        if (key.presence.kind == Presence::Kind::when) {
            const auto* condition = schema.find_key(key.presence.key);
            ASSERT_NE(condition, nullptr) << key.path;
            // Conditional keys are checked after the keys their condition reads.
            EXPECT_NE(condition->presence.kind, Presence::Kind::when) << key.path;
            EXPECT_EQ(condition->kind, ValueKind::choice) << key.path;
        }
        if (key.kind == ValueKind::real && key.presence.kind == Presence::Kind::optional &&
            key.presence.default_note.empty()) {
            // Defaults (from CaseConfig) satisfy their own range.
            const double file_value =
                unit_from_si(std::get<double>(*key.fetch(CaseConfig{})), key.unit);
            if (key.lower) {
                EXPECT_TRUE(key.lower->inclusive ? file_value >= key.lower->value
                                                 : file_value > key.lower->value)
                    << key.path;
            }
            if (key.upper) {
                EXPECT_TRUE(key.upper->inclusive ? file_value <= key.upper->value
                                                 : file_value < key.upper->value)
                    << key.path;
            }
        }
    }
    for (const auto& rule : schema.rules)
        for (const auto& key : rule.keys)
            EXPECT_NE(schema.find_key(key), nullptr) << key;
}

// Catches a row wired to the wrong field: storing one key must leave all others as
// they were.
TEST(CaseConfigSchema, EveryKeyStoresItsOwnField) {
    const auto& schema = case_schema();
    for (const auto& key : schema.keys) {
        CaseConfig config;
        SchemaValue value;
        switch (key.kind) {
        case ValueKind::real:
            value = 12345.678;
            break;
        case ValueKind::integer:
            value = std::int64_t{424242};
            break;
        case ValueKind::text:
            value = std::string("some text");
            break;
        case ValueKind::choice: {
            // A choice other than the default one.
            const auto current = key.fetch(config);
            value = key.choices.back() == std::get<std::string>(*current) ? key.choices.front()
                                                                          : key.choices.back();
            break;
        }
        }
        key.store(config, value);
        EXPECT_EQ(key.fetch(config), value) << key.path;
        for (const auto& other : schema.keys)
            if (other.path != key.path) {
                EXPECT_EQ(other.fetch(config), other.fetch(CaseConfig{}))
                    << "storing " << key.path << " changed " << other.path;
            }
    }
}

TEST(CaseConfigSchema, EditDistance) {
    EXPECT_EQ(edit_distance("", "abc"), 3u);
    EXPECT_EQ(edit_distance("beta", "beta"), 0u);
    EXPECT_EQ(edit_distance("strenght", "strength"), 1u); // a transposition counts once
    EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
}

TEST(CaseConfigSchema, FormatsNumbersShortly) {
    EXPECT_EQ(format_number(0.55), "0.55");
    EXPECT_EQ(format_number(66), "66");
    EXPECT_EQ(format_number(1e-6), "1e-6");
    EXPECT_EQ(format_number(2e9), "2e9");
    EXPECT_EQ(unit_to_si(0.5, Unit{"mm", 1e-3}), 5e-4);
    EXPECT_EQ(unit_to_si(66, Unit{"GPa", 1e9}), 66e9);
}

// ---------------------------------------------------------------------------------
// The doc page
// ---------------------------------------------------------------------------------

namespace {

std::filesystem::path doc_path() {
    return std::filesystem::path(HFDEM_SOURCE_DIR) / "docs" / "input-format.md";
}

std::string read_text(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

} // namespace

// The key reference of docs/input-format.md is generated from the schema. After
// changing the schema, regenerate it with
//   HFDEM_REGENERATE_DOCS=1 ./build/hfdem_unit_tests --gtest_filter='CaseConfigDocs*'
TEST(CaseConfigDocs, KeyReferenceIsGeneratedFromTheSchema) {
    std::string doc = read_text(doc_path());
    const auto begin = doc.find(schema_doc_begin_marker);
    const auto end = doc.find(schema_doc_end_marker);
    ASSERT_NE(begin, std::string::npos) << doc_path() << " lacks the begin marker";
    ASSERT_NE(end, std::string::npos) << doc_path() << " lacks the end marker";
    const std::size_t stop = doc.find('\n', end);
    const std::size_t length = (stop == std::string::npos ? doc.size() : stop + 1) - begin;
    const std::string generated = case_schema_markdown();
    if (std::getenv("HFDEM_REGENERATE_DOCS")) {
        doc.replace(begin, length, generated);
        std::ofstream(doc_path(), std::ios::binary) << doc;
        GTEST_SKIP() << "regenerated " << doc_path();
    }
    EXPECT_EQ(doc.substr(begin, length), generated)
        << "docs/input-format.md is out of date; regenerate it with HFDEM_REGENERATE_DOCS=1";
}

TEST(CaseConfigDocs, EveryKeyAndTableIsDocumented) {
    const std::string doc = read_text(doc_path());
    for (const auto& table : case_schema().tables) {
        if (!table.name.empty()) {
            EXPECT_NE(doc.find("### `[" + table.name + "]`"), std::string::npos) << table.name;
        }
    }
    for (const auto& key : case_schema().keys) {
        // Each key is a row of its table's section.
        const auto section = doc.find(key.table().empty() ? std::string("### Top level")
                                                          : "### `[" + key.table() + "]`");
        ASSERT_NE(section, std::string::npos) << key.path;
        const auto next = doc.find("\n### ", section + 1);
        const auto row = doc.find("| `" + key.name() + "` |", section);
        EXPECT_TRUE(row != std::string::npos && row < next) << key.path << " not documented";
    }
}

// The error example of the doc page is the loader's real output.
TEST(CaseConfigDocs, ErrorExampleIsRealOutput) {
    const std::string example = R"(scenario = "ucs"
[specimen]
outline = "rectangle"
width_mm = 50
height_mm = 100
radius_max_mm = 8
[rock]
youngs_modulus_gpa = 66
poisson_ratio = 0.5
tensile_strength_mpa = "15.8"
[damping]
friction = 0.3
)";
    std::string messages;
    try {
        parse_case_text(example, "bad.toml");
    } catch (const InputError& error) {
        messages = error.what();
    }
    ASSERT_FALSE(messages.empty());
    const std::string doc = read_text(doc_path());
    EXPECT_NE(doc.find(example), std::string::npos) << "example file not in the docs";
    EXPECT_NE(doc.find(messages), std::string::npos) << "update the docs with:\n" << messages;
}
