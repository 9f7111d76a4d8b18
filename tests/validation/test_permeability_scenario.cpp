// The permeability test (spec section 12) end to end through the command line, on a
// small permeameter: what summary.json, timeseries.csv and the ParaView snapshots
// hold, and the case loader's rule on the side pressures.

#include "../support/run_hfdem.hpp"
#include "../support/scratch_directory.hpp"
#include "../support/text_files.hpp"
#include "../support/vtk_reader.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;
using hfdem::test::Outcome;
using hfdem::test::read;
using hfdem::test::run_hfdem;

namespace {

// 40 x 20 mm, r 0.5-1.0 mm (about 390 particles), 0.2 MPa in, 0.1 MPa out; the coupled
// settling phase kept short.
const std::string small_permeameter = R"(scenario = "permeability"
title = "small permeameter"
[specimen]
outline = "rectangle"
width_mm = 40.0
height_mm = 20.0
radius_min_mm = 0.5
radius_max_mm = 1.0
seed = 1
[time]
density_scaling = 100.0
[fluid.boundary]
left = "fixed_pressure"
left_pressure_mpa = 0.2
right = "fixed_pressure"
right_pressure_mpa = 0.1
bottom = "no_flow"
top = "no_flow"
[permeability]
settle_max_steps = 2000
)";

constexpr double p_in = 0.2e6, p_out = 0.1e6;
constexpr double width = 40e-3, height = 20e-3;

fs::path scratch(const std::string& name) {
    return hfdem::test::scratch_directory("permeability", name);
}

std::vector<std::string> split(const std::string& line, char separator) {
    std::vector<std::string> out;
    std::stringstream s(line);
    std::string field;
    while (std::getline(s, field, separator))
        out.push_back(field);
    return out;
}

// The header the scenario writes: one row per fluid step with the columns
// docs/fluid-coupling.md lists (phase, fluid time, step, Q_in, Q_out, k, balance
// error, stored volume), plus the step's dt, in this order and with their units.
const std::string timeseries_header =
    "phase,fluid_step,fluid_time_s,fluid_dt_s,q_in_m3_s,q_out_m3_s,permeability_m2,"
    "fluid_balance_relative_error,stored_volume_m3";

} // namespace

TEST(PermeabilityScenario, SmallPermeameterEndToEnd) {
    const auto start = std::chrono::steady_clock::now();
    const fs::path dir = scratch("run");
    std::ofstream(dir / "case.toml") << small_permeameter;
    const Outcome o = run_hfdem("run " + (dir / "case.toml").string() + " --out " +
                                (dir / "out").string() + " --threads 1");
    ASSERT_EQ(o.exit_code, 0) << o.output;
    const fs::path out = dir / "out";

    // summary.json
    const auto s = nlohmann::json::parse(read(out / "summary.json"));
    EXPECT_EQ(s["scenario"], "permeability");
    EXPECT_EQ(s["fluid_scheme"], "implicit");
    EXPECT_TRUE(s["steady"].get<bool>());
    EXPECT_EQ(s["stop_reason"], "steady");
    const double k = s["permeability_m2"].get<double>();
    const double q_in = s["q_in_m3_s"].get<double>(), q_out = s["q_out_m3_s"].get<double>();
    EXPECT_GT(k, 0.0);
    EXPECT_GT(q_in, 0.0);
    EXPECT_NEAR(q_out, q_in, 1e-4 * q_in); // permeability.steady_tolerance (default)
    EXPECT_LT(s["fluid_balance_relative_error"].get<double>(), 1e-9);
    EXPECT_EQ(s["coupled_steps"].get<int>(), 2000);
    // E26 from the reported flows and geometry (unconfined: the outline's W and H).
    const double mu = s["viscosity_pa_s"].get<double>();
    EXPECT_DOUBLE_EQ(s["flow_length_m"].get<double>(), width);
    EXPECT_DOUBLE_EQ(s["flow_height_m"].get<double>(), height);
    EXPECT_NEAR(k, 0.5 * (q_in + q_out) * mu * width / (height * 1.0 * (p_in - p_out)), 1e-12 * k);
    // The lattice of the same channels: within a factor 2.
    const double lattice = s["lattice_estimate_m2"].get<double>();
    EXPECT_GT(k, 0.5 * lattice);
    EXPECT_LT(k, 2.0 * lattice);

    // timeseries.csv: the header, one row per fluid step of the two steady phases.
    std::istringstream csv(read(out / "timeseries.csv"));
    std::string line;
    ASSERT_TRUE(std::getline(csv, line));
    EXPECT_EQ(line, timeseries_header);
    std::vector<std::vector<std::string>> rows;
    while (std::getline(csv, line))
        rows.push_back(split(line, ','));
    ASSERT_FALSE(rows.empty());
    long frozen = 0, settled = 0;
    for (const auto& row : rows) {
        ASSERT_EQ(row.size(), 9u) << line;
        EXPECT_TRUE(row[0] == "frozen" || row[0] == "settled") << row[0];
        (row[0] == "frozen" ? frozen : settled) += 1;
    }
    EXPECT_EQ(frozen + settled, s["fluid_steps"].get<long>());
    EXPECT_EQ(rows.front()[0], "frozen");
    EXPECT_EQ(rows.back()[0], "settled");
    EXPECT_NEAR(std::stod(rows.back()[6]), k, 1e-8 * k); // printed to 9 digits

    // snapshots.pvd and every file it lists.
    const auto entries = hfdem::test::read_pvd(out / "snapshots.pvd");
    const auto datasets = hfdem::test::read_pvd_datasets(out / "snapshots.pvd");
    // initial and steady: particles (part 0), domains (1), intact bonds (2); no cracks (3).
    ASSERT_EQ(entries.size(), 6u);
    ASSERT_EQ(datasets.size(), entries.size());
    const auto particles = s["particles"].get<std::size_t>();
    const auto domains = s["domains"].get<std::size_t>();
    for (std::size_t e = 0; e < entries.size(); ++e) {
        const hfdem::test::VtkFileSummary& d = datasets[e];
        const bool steady = entries[e].file.find("steady") != std::string::npos;
        EXPECT_DOUBLE_EQ(entries[e].timestep, steady ? s["fluid_time_s"].get<double>() : 0.0);
        if (entries[e].file.find("_particles.vtp") != std::string::npos) {
            EXPECT_EQ(entries[e].part, 0);
            EXPECT_EQ(d.number_of_points, particles) << entries[e].file;
            EXPECT_EQ(d.point_array("fluid_force_n").tuples(), particles) << entries[e].file;
            continue;
        }
        if (entries[e].file.find("_bonds.vtp") != std::string::npos) {
            EXPECT_EQ(entries[e].part, 2);
            EXPECT_GT(d.number_of_lines, 0u) << entries[e].file; // the intact ones
            EXPECT_LE(d.number_of_lines, s["bonds"].get<std::size_t>()) << entries[e].file;
            EXPECT_EQ(d.cell_array("normal_force_n").tuples(), d.number_of_lines);
            continue;
        }
        ASSERT_NE(entries[e].file.find("_domains.vtp"), std::string::npos) << entries[e].file;
        EXPECT_EQ(entries[e].part, 1);
        // One polygon per domain (no topology change in this run), an array entry each.
        if (steady || s["topology_changes"].get<int>() == 0) {
            EXPECT_EQ(d.number_of_polys, domains) << entries[e].file;
        }
        const auto& pressure = d.cell_array("pressure_pa");
        const auto& saturation = d.cell_array("saturation");
        ASSERT_EQ(pressure.tuples(), d.number_of_polys) << entries[e].file;
        ASSERT_EQ(saturation.tuples(), d.number_of_polys) << entries[e].file;
        for (std::size_t c = 0; c < d.number_of_polys; ++c) {
            // Saturated at 0 Pa before the flow; at steady state every domain lies
            // between the outlet and the inlet pressure (the maximum principle).
            EXPECT_EQ(saturation.values[c], 1.0) << entries[e].file << " cell " << c;
            if (steady) {
                EXPECT_GT(pressure.values[c], p_out - 0.01 * (p_in - p_out)) << c;
                EXPECT_LT(pressure.values[c], p_in + 0.01 * (p_in - p_out)) << c;
            } else {
                EXPECT_EQ(pressure.values[c], 0.0) << c;
            }
        }
    }
    std::printf("{\"test\": \"permeability_scenario\", \"particles\": %zu, \"domains\": %zu, "
                "\"k\": %.4g, \"lattice_estimate\": %.4g, \"k_before_settling\": %.4g, "
                "\"imbalance\": %.3g, \"balance\": %.3g, \"fluid_steps\": %ld, \"seconds\": "
                "%.3f}\n",
                particles, domains, k, lattice, s["permeability_before_settling_m2"].get<double>(),
                std::abs(q_in - q_out) / q_in, s["fluid_balance_relative_error"].get<double>(),
                frozen + settled,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    fs::remove_all(dir);
}

TEST(PermeabilityScenario, InletBelowOutletIsRefusedNamingTheKey) {
    const fs::path dir = scratch("refused");
    std::string text = small_permeameter;
    const std::string inlet = "left_pressure_mpa = 0.2";
    text.replace(text.find(inlet), inlet.size(), "left_pressure_mpa = 0.05");
    std::ofstream(dir / "case.toml") << text;
    const Outcome o =
        run_hfdem("run " + (dir / "case.toml").string() + " --out " + (dir / "out").string());
    EXPECT_EQ(o.exit_code, 2) << o.output;
    EXPECT_NE(o.output.find("fluid.boundary.left_pressure_mpa"), std::string::npos) << o.output;
    EXPECT_FALSE(fs::exists(dir / "out"));
    fs::remove_all(dir);
}
