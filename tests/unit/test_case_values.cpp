// A case as data (io/case_values.hpp) and overrides (CaseOverride): the resolved case
// of every shipped example loads back to the same case bit for bit (the checkpoint's
// fingerprint and every entry), and a --set override gives the case of the edited file.

#include "core/error.hpp"
#include "io/case_config.hpp"
#include "io/case_values.hpp"
#include "io/checkpoint.hpp"

#include <filesystem>
#include <gtest/gtest.h>
#include <string>
#include <vector>

using namespace hfdem;

namespace {

const std::string small_case = R"(scenario = "hydrofrac"
title = "a \"quoted\" title"
[specimen]
outline = "rectangle"
width_mm = 30.0
height_mm = 30.0
borehole_diameter_mm = 6.0
radius_min_mm = 0.5
radius_max_mm = 1.0
[rock]
young_modulus_gpa = 66
tensile_strength_mpa = 15.8
shear_strength_mpa = 157.5
[fluid]
viscosity_pa_s = 1.0e-4
[injection]
pressurizing_rate_mpa_s = 1000.0
)";

std::string entries_text(const CaseConfig& config) {
    return case_entries_json(config).dump();
}

} // namespace

TEST(CaseValues, ResolvedCasesOfTheExamplesLoadBackToTheSameCase) {
    const auto examples = std::filesystem::path(HFDEM_SOURCE_DIR) / "examples";
    int checked = 0;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(examples)) {
        if (entry.path().extension() != ".toml")
            continue;
        const CaseConfig config = load_case_file(entry.path().string());
        const std::string text = resolved_case_toml(config, "# resolved\n");
        const CaseConfig again = parse_case_text(text, "resolved.toml");
        EXPECT_EQ(case_fingerprint(again), case_fingerprint(config)) << entry.path() << "\n"
                                                                     << text;
        EXPECT_EQ(entries_text(again), entries_text(config)) << entry.path();
        EXPECT_EQ(again.title, config.title);
        ++checked;
    }
    EXPECT_GT(checked, 15);
}

TEST(CaseValues, EveryApplicableKeyIsWrittenDefaultsIncluded) {
    const CaseConfig config = parse_case_text(small_case, "small.toml");
    const auto json = case_entries_json(config);
    // Given, in the file's unit.
    EXPECT_EQ(json["rock.young_modulus_gpa"], 66.0);
    EXPECT_EQ(json["specimen.radius_min_mm"], 0.5);
    // Left out, its default.
    EXPECT_EQ(json["fluid.closure_stress_mpa"], 6.0);
    EXPECT_EQ(json["injection.stop_at_fluid_boundary"], true);
    EXPECT_EQ(json["fluid.pore_capacity"], "skeleton");
    // Not applicable to a rectangle: left out.
    EXPECT_FALSE(json.contains("specimen.diameter_mm"));
    const std::string text = resolved_case_toml(config, "");
    EXPECT_NE(text.find("title = \"a \\\"quoted\\\" title\"\n"), std::string::npos) << text;
    EXPECT_NE(text.find("\n[injection]\n"), std::string::npos) << text;
    EXPECT_NE(text.find("stop_at_edge = false\n"), std::string::npos) << text;
}

TEST(CaseOverrides, ASetValueIsTheEditedFilesValue) {
    std::string edited = small_case;
    const std::string from = "viscosity_pa_s = 1.0e-4";
    edited.replace(edited.find(from), from.size(), "viscosity_pa_s = 0.1\nscheme = \"explicit\"");
    edited += "stop_at_edge = true\n";
    const CaseConfig by_file = parse_case_text(edited, "edited.toml");
    const CaseConfig by_set = parse_case_text(
        small_case, "small.toml",
        {parse_case_override("fluid.viscosity_pa_s=0.1"),
         parse_case_override("fluid.scheme = explicit"), // not TOML: read as the string
         parse_case_override("injection.stop_at_edge=true")});
    EXPECT_EQ(entries_text(by_set), entries_text(by_file));
    EXPECT_EQ(case_fingerprint(by_set), case_fingerprint(by_file));
    // A table the file does not have is made.
    const CaseConfig new_table =
        parse_case_text(small_case, "small.toml", {parse_case_override("time.safety_factor=0.5")});
    EXPECT_EQ(new_table.time.safety_factor, 0.5);
}

TEST(CaseOverrides, BadOverridesNameTheKeyAndSaySetByTheCommandLine) {
    const auto message = [](std::vector<CaseOverride> overrides) {
        try {
            parse_case_text(small_case, "small.toml", overrides);
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    const std::string range = message({{"fluid.viscosity_pa_s", "-1"}});
    EXPECT_NE(range.find("key 'fluid.viscosity_pa_s': got -1, expected 1e-6 <= value <= 1e6"),
              std::string::npos)
        << range;
    EXPECT_NE(range.find("(set by --set)"), std::string::npos) << range;
    EXPECT_EQ(range.find(":1:"), std::string::npos) << "a line of the override's text: " << range;
    const std::string unknown = message({{"fluid.viscosty_pa_s", "0.1"}});
    EXPECT_NE(unknown.find("did you mean 'viscosity_pa_s'"), std::string::npos) << unknown;
    const std::string through = message({{"rock.young_modulus_gpa.x", "1"}});
    EXPECT_NE(through.find("young_modulus_gpa is a value, not a table"), std::string::npos)
        << through;
    EXPECT_THROW(parse_case_override("no equals sign"), InputError);
    EXPECT_THROW(parse_case_override("=1"), InputError);
}
