// The hydraulic fracturing test (spec sections 6 and 10, docs/hydrofrac.md) end to end
// through the command line, on a tiny confined specimen: cracks start at the borehole,
// the initiation pressure is at most the breakdown pressure, the fluid balance closes,
// and summary.json's crack counts are the catalogue's.

#include "../support/run_hfdem.hpp"
#include "../support/scratch_directory.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using hfdem::test::Outcome;
using hfdem::test::run_hfdem;

namespace {

// 30 x 30 mm, r 0.5-1.0 mm, a 6 mm borehole, model B, 10/5 MPa, the low-viscosity fluid,
// drained sides. The masses are scaled by 100 and R is raised to 2e4 MPa/s (20 times the
// default) so that the test runs in seconds.
const std::string tiny_case = R"(scenario = "hydrofrac"
title = "tiny hydrofrac"
[specimen]
outline = "rectangle"
width_mm = 30.0
height_mm = 30.0
borehole_diameter_mm = 6.0
radius_min_mm = 0.5
radius_max_mm = 1.0
seed = 1
[rock]
young_modulus_gpa = 84
stiffness_ratio = 0.7
tensile_strength_mpa = 21
shear_strength_mpa = 249
[time]
density_scaling = 100.0
[output]
interval_steps = 200
[fluid]
zero_load_aperture_m = 5.775e-7
viscosity_pa_s = 1.0e-4
[confinement]
stress_x_mpa = 10.0
stress_y_mpa = 5.0
ramp_steps = 5000
[injection]
pressurizing_rate_mpa_s = 20000.0
max_time_s = 0.02
)";

std::string read(const fs::path& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

std::vector<std::string> split(const std::string& line, char separator) {
    std::vector<std::string> out;
    std::stringstream s(line);
    std::string field;
    while (std::getline(s, field, separator))
        out.push_back(field);
    return out;
}

} // namespace

TEST(HydrofracScenario, TinySpecimenFracturesFromTheBorehole) {
    const fs::path dir = hfdem::test::scratch_directory("hydrofrac", "tiny");
    std::ofstream(dir / "case.toml") << tiny_case;
    const fs::path out = dir / "out";
    const Outcome o = run_hfdem("run " + (dir / "case.toml").string() + " --out " + out.string() +
                                " --threads 2 --overwrite");
    ASSERT_EQ(o.exit_code, 0) << o.output;

    const auto s = nlohmann::json::parse(read(out / "summary.json"));
    EXPECT_EQ(s["scenario"], "hydrofrac");
    ASSERT_TRUE(s["crack_initiation_pressure_mpa"].is_number()) << s.dump(2);
    const double initiation = s["crack_initiation_pressure_mpa"];
    const double breakdown = s["breakdown_pressure_mpa"];
    EXPECT_GT(initiation, 0.0);
    EXPECT_LE(initiation, breakdown);
    EXPECT_LT(s["fluid_balance_relative_error"].get<double>(), 1e-9);
    EXPECT_GT(s["injection_rate_m3_s"].get<double>(), 0.0);
    EXPECT_FALSE(s["stop_reason"].get<std::string>().empty());
    // The first crack after injection starts lies near the borehole (radius 3 mm): within
    // a few particle diameters of its wall.
    EXPECT_LT(s["first_crack_distance_from_centre_mm"].get<double>(), 3.0 + 4.0) << s.dump(2);

    // The catalogue: one row per crack after the header.
    std::ifstream cracks(out / "cracks.csv");
    ASSERT_TRUE(cracks) << "no cracks.csv";
    std::string line;
    std::getline(cracks, line);
    const auto header = split(line, ',');
    std::size_t mode_column = header.size();
    for (std::size_t k = 0; k < header.size(); ++k)
        if (header[k] == "mode")
            mode_column = k;
    ASSERT_LT(mode_column, header.size()) << line;
    std::int64_t tensile = 0, shear = 0;
    while (std::getline(cracks, line)) {
        const auto fields = split(line, ',');
        ASSERT_GT(fields.size(), mode_column);
        (fields[mode_column] == "tensile" ? tensile : shear)++;
    }
    EXPECT_GT(tensile + shear, 0);
    EXPECT_EQ(s["cracks_tensile"].get<std::int64_t>(), tensile);
    EXPECT_EQ(s["cracks_shear"].get<std::int64_t>(), shear);

    // The timeseries: the documented columns and a row per output interval.
    std::ifstream series(out / "timeseries.csv");
    ASSERT_TRUE(series);
    std::getline(series, line);
    EXPECT_EQ(line, "time_s,step,borehole_pressure_mpa,injected_volume_m3,"
                    "wall_left_stress_mpa,wall_right_stress_mpa,wall_bottom_stress_mpa,"
                    "wall_top_stress_mpa,cracks_tensile,cracks_shear,kinetic_energy_j,"
                    "fluid_stored_m3,fluid_outflow_m3,fluid_balance_relative_error");
    int rows = 0;
    while (std::getline(series, line))
        ++rows;
    EXPECT_GE(rows, 2);
    EXPECT_TRUE(fs::exists(out / "snapshots.pvd"));
}
