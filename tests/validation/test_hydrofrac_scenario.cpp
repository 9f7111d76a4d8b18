// The hydraulic fracturing test (spec sections 6 and 10, docs/hydrofrac.md) end to end
// through the command line, on a tiny confined specimen: cracks start at the borehole,
// the initiation pressure is at most the breakdown pressure, the fluid balance closes,
// summary.json's quantities are those recomputed from cracks.csv and timeseries.csv, the
// snapshots and stress maps parse, and the fluid front is found.

#include "../support/run_hfdem.hpp"
#include "../support/scratch_directory.hpp"
#include "../support/text_files.hpp"
#include "../support/tiny_cases.hpp"
#include "../support/vtk_reader.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using hfdem::test::Outcome;
using hfdem::test::read;
using hfdem::test::run_hfdem;

namespace {

// 30 x 30 mm, r 0.5-1.0 mm, a 6 mm borehole, model B, 10/5 MPa, the low-viscosity fluid,
// drained sides. The masses are scaled by 100 and R is raised to 2e4 MPa/s (20 times the
// default) so that the test runs in seconds.
const std::string tiny_case = hfdem::test::tiny_hydrofrac_specimen(30.0, 1) + R"([output]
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
stop_at_edge = true
)";

std::vector<std::string> split(const std::string& line, char separator) {
    std::vector<std::string> out;
    std::stringstream s(line);
    std::string field;
    while (std::getline(s, field, separator))
        out.push_back(field);
    return out;
}

// A CSV file as a header and rows of fields (empty fields kept).
struct Table {
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;
    std::size_t column(const std::string& name) const {
        for (std::size_t k = 0; k < header.size(); ++k)
            if (header[k] == name)
                return k;
        ADD_FAILURE() << "no column " << name;
        return 0;
    }
    double number(std::size_t row, const std::string& name) const {
        return std::stod(rows.at(row).at(column(name)));
    }
};

Table read_table(const fs::path& path) {
    std::ifstream in(path);
    EXPECT_TRUE(in) << "no " << path;
    Table t;
    std::string line;
    std::getline(in, line);
    t.header = split(line, ',');
    while (std::getline(in, line)) {
        auto fields = split(line, ',');
        if (!line.empty() && line.back() == ',')
            fields.emplace_back(); // getline drops a last empty field
        t.rows.push_back(std::move(fields));
    }
    return t;
}

// The principal axis of the covariance of points, degrees from +x in [0, 180): the
// spec's fracture azimuth, recomputed here from cracks.csv.
double covariance_azimuth(const std::vector<double>& x, const std::vector<double>& y) {
    double mx = 0.0, my = 0.0;
    for (std::size_t k = 0; k < x.size(); ++k)
        mx += x[k], my += y[k];
    mx /= static_cast<double>(x.size());
    my /= static_cast<double>(y.size());
    double sxx = 0.0, syy = 0.0, sxy = 0.0;
    for (std::size_t k = 0; k < x.size(); ++k) {
        sxx += (x[k] - mx) * (x[k] - mx);
        syy += (y[k] - my) * (y[k] - my);
        sxy += (x[k] - mx) * (y[k] - my);
    }
    // The eigenvector of the larger eigenvalue of [[sxx, sxy], [sxy, syy]].
    const double lambda =
        0.5 * (sxx + syy) + std::sqrt(0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy);
    double angle = std::atan2(lambda - sxx, sxy) * 180.0 / std::numbers::pi;
    if (sxy == 0.0)
        angle = sxx >= syy ? 0.0 : 90.0;
    angle = std::fmod(angle + 360.0, 180.0);
    return angle;
}

Outcome run_case(const fs::path& dir, const std::string& text, const std::string& flags) {
    std::ofstream(dir / "case.toml") << text;
    return run_hfdem("run " + (dir / "case.toml").string() + " --out " + (dir / "out").string() +
                     " --threads 2 --overwrite " + flags);
}

} // namespace

// One run of the tiny case: summary.json against what cracks.csv and timeseries.csv
// hold, the snapshots, the stress maps and the physics of a borehole breakdown.
TEST(HydrofracScenario, TinySpecimenFracturesFromTheBoreholeAndReportsConsistently) {
    const fs::path dir = hfdem::test::scratch_directory("hydrofrac", "tiny");
    const Outcome o = run_case(dir, tiny_case, "");
    ASSERT_EQ(o.exit_code, 0) << o.output;
    const fs::path out = dir / "out";
    // The progress line (stderr is not a terminal here: plain lines).
    EXPECT_NE(o.output.find("[hydrofrac] confinement | step "), std::string::npos) << o.output;
    EXPECT_EQ(o.output.find('\r'), std::string::npos);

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

    // cracks.csv: the summary's crack statistics recomputed.
    const Table cracks = read_table(out / "cracks.csv");
    ASSERT_FALSE(cracks.rows.empty());
    const std::int64_t injection_step = s["injection_start_step"];
    std::int64_t tensile = 0, shear = 0;
    double energy_tensile = 0.0, energy_shear = 0.0, length = 0.0;
    std::vector<double> x, y;
    std::optional<std::size_t> first_injection_crack;
    for (std::size_t k = 0; k < cracks.rows.size(); ++k) {
        const bool is_tensile = cracks.rows[k][cracks.column("mode")] == "tensile";
        (is_tensile ? tensile : shear)++;
        (is_tensile ? energy_tensile : energy_shear) += cracks.number(k, "energy_j");
        length += cracks.number(k, "length_mm");
        x.push_back(cracks.number(k, "x_mm"));
        y.push_back(cracks.number(k, "y_mm"));
        const auto step = static_cast<std::int64_t>(cracks.number(k, "step"));
        if (step >= injection_step) {
            if (!first_injection_crack)
                first_injection_crack = k;
            // Every crack of the injection carries the pressure of its step: the borehole
            // is pressurized by then.
            EXPECT_GT(cracks.number(k, "borehole_pressure_mpa"), 0.0) << "crack " << k;
        }
    }
    EXPECT_EQ(s["cracks_tensile"].get<std::int64_t>(), tensile);
    EXPECT_EQ(s["cracks_shear"].get<std::int64_t>(), shear);
    EXPECT_DOUBLE_EQ(s["tensile_percent"].get<double>(),
                     100.0 * static_cast<double>(tensile) / static_cast<double>(tensile + shear));
    // cracks.csv carries 6 significant digits of energies and pressures, 9 of the rest.
    EXPECT_NEAR(s["crack_energy_tensile_j"].get<double>(), energy_tensile, 1e-5 * energy_tensile);
    EXPECT_NEAR(s["crack_energy_shear_j"].get<double>(), energy_shear, 1e-5 * energy_shear + 1e-12);
    EXPECT_NEAR(s["total_crack_length_mm"].get<double>(), length, 1e-7 * length);
    ASSERT_TRUE(s["fracture_azimuth_deg"].is_number());
    EXPECT_NEAR(s["fracture_azimuth_deg"].get<double>(), covariance_azimuth(x, y), 1e-4);
    // sigma_x = 10 > sigma_y = 5 MPa: the fracture runs along x. On this coarse specimen
    // (420 particles, about 25 cracks) the grain structure deflects it: measured 10.2
    // degrees from x for seed 1 (13.3, 6.1 and 0.5 for seeds 2, 3 and 4).
    const double azimuth = s["fracture_azimuth_deg"];
    EXPECT_LT(std::min(azimuth, 180.0 - azimuth), 15.0) << azimuth;
    ASSERT_TRUE(first_injection_crack);
    EXPECT_NEAR(initiation, cracks.number(*first_injection_crack, "borehole_pressure_mpa"),
                1e-5 * initiation);
    EXPECT_EQ(s["crack_initiation_step"].get<std::int64_t>(),
              static_cast<std::int64_t>(cracks.number(*first_injection_crack, "step")));

    // timeseries.csv: the documented columns; the breakdown is the peak over every step,
    // so at least the largest sampled pressure.
    const Table series = read_table(out / "timeseries.csv");
    EXPECT_EQ(series.header,
              split("time_s,time_since_injection_s,step,borehole_pressure_mpa,injected_volume_m3,"
                    "wall_left_stress_mpa,wall_right_stress_mpa,wall_bottom_stress_mpa,"
                    "wall_top_stress_mpa,cracks_tensile,cracks_shear,kinetic_energy_j,"
                    "fluid_stored_m3,fluid_outflow_m3,fluid_balance_relative_error",
                    ','));
    ASSERT_GE(series.rows.size(), 2u);
    double sampled_peak = 0.0;
    for (std::size_t k = 0; k < series.rows.size(); ++k) {
        sampled_peak = std::max(sampled_peak, series.number(k, "borehole_pressure_mpa"));
        EXPECT_LT(std::abs(series.number(k, "fluid_balance_relative_error")), 1e-9);
    }
    EXPECT_GE(breakdown, sampled_peak * (1.0 - 1e-8));
    // The row of the breakdown step is there (between the output intervals' rows, in step
    // order): the pressure curve goes through the peak.
    std::size_t peak_rows = 0;
    for (std::size_t k = 0; k < series.rows.size(); ++k) {
        if (k > 0) {
            EXPECT_LT(series.number(k - 1, "step"), series.number(k, "step")) << k;
        }
        if (series.number(k, "step") == s["breakdown_step"].get<double>()) {
            ++peak_rows;
            EXPECT_NEAR(series.number(k, "borehole_pressure_mpa"), breakdown, 1e-8 * breakdown);
            EXPECT_NEAR(series.number(k, "time_s"), s["breakdown_time_s"].get<double>(),
                        1e-8 * s["breakdown_time_s"].get<double>());
        }
    }
    EXPECT_EQ(peak_rows, 1u);
    const std::size_t last = series.rows.size() - 1;
    EXPECT_EQ(series.number(last, "cracks_tensile"), static_cast<double>(tensile));
    EXPECT_EQ(series.number(last, "cracks_shear"), static_cast<double>(shear));

    // The snapshots: the key moments in order, before_initiation at the step of the first
    // crack (the state at its start), the breakdown at the peak's step.
    std::vector<std::string> labels;
    for (const auto& snap : s["snapshots"]) {
        labels.push_back(snap["label"]);
        if (snap["label"] == "before_initiation") {
            EXPECT_EQ(snap["step"], s["crack_initiation_step"]);
        }
        if (snap["label"] == "breakdown") {
            EXPECT_EQ(snap["step"], s["breakdown_step"]);
        }
        if (snap["label"] == "before_injection") {
            EXPECT_EQ(snap["step"], s["injection_start_step"]);
        }
    }
    EXPECT_EQ(labels, (std::vector<std::string>{"before_injection", "before_initiation",
                                                "breakdown", "final"}));
    // Every VTK file parses with its declared sizes; the .pvd lists each (time, part) once,
    // in time order, and every file it names exists.
    const auto entries = hfdem::test::read_pvd(out / "snapshots.pvd");
    ASSERT_FALSE(entries.empty());
    for (std::size_t k = 0; k < entries.size(); ++k) {
        EXPECT_TRUE(fs::exists(out / entries[k].file)) << entries[k].file;
        if (k > 0) {
            EXPECT_GE(entries[k].timestep, entries[k - 1].timestep);
        }
        for (std::size_t j = 0; j < k; ++j)
            EXPECT_FALSE(entries[j].timestep == entries[k].timestep &&
                         entries[j].part == entries[k].part)
                << entries[k].file;
    }
    std::size_t files = 0;
    for (const auto& f : fs::directory_iterator(out / "snapshots")) {
        ++files;
        hfdem::test::VtkFileSummary v;
        ASSERT_NO_THROW(v = hfdem::test::read_vtp(f.path())) << f.path();
        const std::string name = f.path().filename().string();
        if (name.ends_with("_particles.vtp")) {
            EXPECT_EQ(v.number_of_verts, s["particles"].get<std::size_t>());
            for (const char* a : {"velocity_m_s", "spin_rad_s", "radius_m", "fluid_force_n",
                                  "stress_xx_yy_xy_pa", "sigma_1_pa", "sigma_2_pa"})
                EXPECT_NE(v.find_point_array(a), nullptr) << name << " " << a;
            const auto& s1 = v.point_array("sigma_1_pa").values;
            const auto& s2 = v.point_array("sigma_2_pa").values;
            for (std::size_t k = 0; k < s1.size(); ++k)
                EXPECT_GE(s1[k], s2[k]);
        } else if (name.ends_with("_cracks.vtp")) {
            const auto& mode = v.cell_array("mode").values;
            for (const double m : mode)
                EXPECT_TRUE(m == 0.0 || m == 1.0);
            EXPECT_NE(v.find_cell_array("energy_j"), nullptr);
            EXPECT_NE(v.find_cell_array("time_s"), nullptr);
            if (name == "final_cracks.vtp") {
                EXPECT_EQ(v.number_of_lines, cracks.rows.size());
            }
        } else if (name.ends_with("_bonds.vtp")) {
            EXPECT_GT(v.number_of_lines, 0u);
            EXPECT_NE(v.find_cell_array("normal_force_n"), nullptr);
        }
    }
    EXPECT_EQ(files, entries.size());
    // The crack dataset at the breakdown holds the cracks formed before its step.
    const auto breakdown_cracks = hfdem::test::read_vtp(out / "snapshots/breakdown_cracks.vtp");
    std::size_t before_peak = 0;
    for (std::size_t k = 0; k < cracks.rows.size(); ++k)
        before_peak += cracks.number(k, "step") < s["breakdown_step"].get<double>() ? 1 : 0;
    EXPECT_EQ(breakdown_cracks.number_of_lines, before_peak);
    // The breakdown snapshot is the state of the peak (replayed from the state kept at the
    // start of its output interval): its borehole domain holds the breakdown pressure,
    // bit for bit (the .vtp numbers round-trip, summary.json prints 17 digits).
    const auto breakdown_domains = hfdem::test::read_vtp(out / "snapshots/breakdown_domains.vtp");
    const auto& cavity = breakdown_domains.cell_array("cavity").values;
    const auto& pressure = breakdown_domains.cell_array("pressure_pa").values;
    double cavity_pressure = -1.0;
    for (std::size_t c = 0; c < cavity.size(); ++c)
        if (cavity[c] == 1.0)
            cavity_pressure = std::max(cavity_pressure, pressure[c]);
    EXPECT_NEAR(cavity_pressure, 1e6 * breakdown, 1e-9 * 1e6 * breakdown);
    // No crack before the initiation: before_initiation has no crack dataset.
    EXPECT_FALSE(fs::exists(out / "snapshots/before_initiation_cracks.vtp"));

    // The stress maps: a 1 mm grid over the 30 x 30 mm outline, x fastest; a valid point
    // has sigma_1 >= sigma_2, an invalid one empty fields.
    for (const char* file :
         {"stress_map_before_injection.csv", "stress_map_before_initiation.csv"}) {
        const Table m = read_table(out / file);
        EXPECT_EQ(m.header, split("x_mm,y_mm,sigma_1_mpa,sigma_2_mpa,valid", ',')) << file;
        ASSERT_EQ(m.rows.size(), 31u * 31u) << file;
        std::size_t valid = 0;
        for (std::size_t k = 0; k < m.rows.size(); ++k) {
            ASSERT_EQ(m.rows[k].size(), 5u) << file << " row " << k;
            EXPECT_DOUBLE_EQ(m.number(k, "x_mm"), static_cast<double>(k % 31));
            EXPECT_DOUBLE_EQ(m.number(k, "y_mm"), static_cast<double>(k / 31));
            const std::string& flag = m.rows[k][4];
            ASSERT_TRUE(flag == "0" || flag == "1") << file << " row " << k;
            if (flag == "1") {
                ++valid;
                EXPECT_GE(m.number(k, "sigma_1_mpa"), m.number(k, "sigma_2_mpa"));
            } else {
                EXPECT_TRUE(m.rows[k][2].empty() && m.rows[k][3].empty()) << file << " " << k;
            }
        }
        EXPECT_GT(valid, m.rows.size() / 2) << file;
    }
    // Kirsch at 2-4 hole radii before injection (measured 1.66 MPa on this coarse
    // specimen, 420 particles; 1.0-1.1 MPa in the larger Kirsch test).
    ASSERT_TRUE(s["kirsch_rms_error_mpa"].is_number());
    EXPECT_LT(s["kirsch_rms_error_mpa"].get<double>(), 3.0);
    EXPECT_EQ(s["kirsch_values"].get<int>(), 12);
    // Saturation: none before injection (S_0 < 1, borehole left out); at initiation the
    // fluid has entered the rock round the hole.
    EXPECT_EQ(s["saturated_area_before_injection_mm2"].get<double>(), 0.0);
    ASSERT_TRUE(s["saturated_area_at_initiation_mm2"].is_number());
    EXPECT_GT(s["saturated_area_at_initiation_mm2"].get<double>(), 0.0);
    EXPECT_LT(s["saturated_area_at_initiation_mm2"].get<double>(), 30.0 * 30.0);
}

// The fluid front: with the edge criterion off the fracture crosses the specimen and the
// borehole's saturated cluster reaches a side; the crack aperture is taken then. Quiet.
TEST(HydrofracScenario, FluidReachesTheBoundaryAndTheCrackApertureIsReported) {
    const fs::path dir = hfdem::test::scratch_directory("hydrofrac", "boundary");
    std::string text = tiny_case;
    const std::string from = "max_time_s = 0.02\nstop_at_edge = true\n";
    text.replace(text.find(from), from.size(),
                 "max_time_s = 0.003\nstop_at_edge = false\nstop_at_fluid_boundary = "
                 "false\nstop_pressure_fraction = 0.01\n");
    // And a snapshot every 2000 injection steps (the injection lasts about 7200).
    const std::string output = "interval_steps = 200\n";
    text.replace(text.find(output), output.size(),
                 "interval_steps = 200\nsnapshot_interval_steps = 2000\n");
    const Outcome o = run_case(dir, text, "--quiet");
    ASSERT_EQ(o.exit_code, 0) << o.output;
    EXPECT_EQ(o.output.find("[hydrofrac]"), std::string::npos) << "--quiet printed progress";
    const auto s = nlohmann::json::parse(read(dir / "out" / "summary.json"));
    ASSERT_TRUE(s["fluid_at_boundary_step"].is_number()) << s.dump(2);
    EXPECT_GT(s["fluid_at_boundary_step"].get<std::int64_t>(),
              s["crack_initiation_step"].get<std::int64_t>());
    ASSERT_TRUE(s["mean_crack_aperture_at_boundary_mm"].is_number());
    const double opening = s["mean_crack_aperture_at_boundary_mm"];
    const double channel = s["mean_crack_channel_aperture_at_boundary_mm"];
    // Open cracks: tens of micrometres (measured 8.6 um), far below a particle radius;
    // the channel aperture adds at most w0 = 0.5775 um (E16) per open crack.
    EXPECT_GT(opening, 1e-3);
    EXPECT_LT(opening, 0.5);
    EXPECT_GT(channel, 0.0);
    EXPECT_LT(channel, opening + 5.775e-4 + 1e-12);
    EXPECT_GT(s["broken_pairs_at_boundary"].get<std::int64_t>(), 0);
    EXPECT_LT(s["fluid_balance_relative_error"].get<double>(), 1e-9);
    // The drained sides take fluid once it is there.
    EXPECT_GT(s["fluid_outflow_m3"].get<double>(), 0.0);
    // The scheduled snapshots: at every multiple of 2000 injection steps, listed in time
    // order among the key moments.
    const std::int64_t injection_step = s["injection_start_step"];
    const std::int64_t steps = s["steps"];
    std::int64_t scheduled = 0;
    for (const auto& snap : s["snapshots"]) {
        const std::string label = snap["label"];
        if (label.starts_with("injection_step_")) {
            ++scheduled;
            const std::int64_t step = snap["step"];
            EXPECT_EQ((step - injection_step) % 2000, 0) << label;
            EXPECT_EQ(std::stoll(label.substr(15)), step - injection_step) << label;
        }
    }
    EXPECT_EQ(scheduled, (steps - injection_step) / 2000);
    EXPECT_GT(scheduled, 0);
    const auto entries = hfdem::test::read_pvd(dir / "out" / "snapshots.pvd");
    for (std::size_t k = 1; k < entries.size(); ++k)
        EXPECT_GE(entries[k].timestep, entries[k - 1].timestep) << entries[k].file;
    for (const auto& e : entries)
        EXPECT_NO_THROW(hfdem::test::read_vtp(dir / "out" / e.file)) << e.file;
}

// The source's measurement point (spec section 10): with the edge stop off and the
// default stop at the fluid boundary, the run goes on after the fluid reached a side for
// the margin (0.1 x the injection time to it) and stops there; the milestones hold the
// catalogue's totals up to their steps, recomputed here from cracks.csv, and the
// breakdown is confirmed by a fall of the borehole pressure in timeseries.csv. Quiet.
TEST(HydrofracScenario, RunEndsAMarginAfterTheFluidReachesTheBoundaryWithItsMilestones) {
    const fs::path dir = hfdem::test::scratch_directory("hydrofrac", "measurement-point");
    std::string text = tiny_case;
    const std::string from = "stop_at_edge = true\n";
    text.replace(text.find(from), from.size(),
                 "stop_at_edge = false\nstop_pressure_fraction = 0\n");
    const Outcome o = run_case(dir, text, "--quiet --no-plots");
    ASSERT_EQ(o.exit_code, 0) << o.output;
    const auto s = nlohmann::json::parse(read(dir / "out" / "summary.json"));
    ASSERT_TRUE(s["fluid_at_boundary_step"].is_number()) << s.dump(2);
    const std::int64_t boundary_step = s["fluid_at_boundary_step"];
    EXPECT_EQ(s["stop_reason"].get<std::string>(),
              "the fluid reached the boundary at step " + std::to_string(boundary_step) +
                  ", and the margin of 0.1 x the injection time to it has passed");
    // Stopped at the first output interval (200 steps) past the margin.
    const double to_boundary = s["fluid_at_boundary_time_since_injection_s"];
    const double injected_for =
        s["simulated_time_s"].get<double>() - s["injection_start_time_s"].get<double>();
    const double dt = s["time_step_s"];
    EXPECT_GE(injected_for, 1.1 * to_boundary);
    EXPECT_LT(injected_for, 1.1 * to_boundary + 200.0 * dt * (1.0 + 1e-9));

    const auto& m = s["milestones"];
    for (const char* name : {"initiation", "breakdown", "fluid_at_boundary", "end"})
        ASSERT_TRUE(m[name].is_object()) << name << ": " << m.dump(2);
    EXPECT_EQ(m["fluid_at_boundary"]["step"].get<std::int64_t>(), boundary_step);
    EXPECT_EQ(m["initiation"]["step"].get<std::int64_t>(),
              s["crack_initiation_step"].get<std::int64_t>() + 1);
    EXPECT_EQ(m["breakdown"]["step"].get<std::int64_t>(), s["breakdown_step"].get<std::int64_t>());
    EXPECT_EQ(m["end"]["step"].get<std::int64_t>(), s["steps"].get<std::int64_t>());
    EXPECT_EQ(m["initiation"]["borehole_pressure_mpa"], s["crack_initiation_pressure_mpa"]);
    EXPECT_EQ(m["breakdown"]["borehole_pressure_mpa"], s["breakdown_pressure_mpa"]);
    EXPECT_EQ(m["fluid_at_boundary"]["mean_crack_aperture_mm"],
              s["mean_crack_aperture_at_boundary_mm"]);
    EXPECT_EQ(m["fluid_at_boundary"]["saturated_area_mm2"], s["saturated_area_at_boundary_mm2"]);
    EXPECT_EQ(m["initiation"]["saturated_area_mm2"], s["saturated_area_at_initiation_mm2"]);
    EXPECT_EQ(m["end"]["cracks_tensile"], s["cracks_tensile"]);
    EXPECT_EQ(m["end"]["total_crack_length_mm"], s["total_crack_length_mm"]);
    EXPECT_EQ(m["end"]["borehole_pressure_mpa"], s["final_borehole_pressure_mpa"]);

    // Each milestone's totals are those of the cracks of the steps before it.
    const Table cracks = read_table(dir / "out" / "cracks.csv");
    std::int64_t previous = -1;
    for (const char* name : {"initiation", "breakdown", "fluid_at_boundary", "end"}) {
        const std::int64_t step = m[name]["step"];
        EXPECT_GE(step, previous) << name;
        previous = step;
        std::int64_t tensile = 0, shear = 0;
        double length = 0.0, energy = 0.0;
        for (std::size_t k = 0; k < cracks.rows.size(); ++k) {
            if (cracks.number(k, "step") >= static_cast<double>(step))
                continue;
            (cracks.rows[k][cracks.column("mode")] == "tensile" ? tensile : shear)++;
            length += cracks.number(k, "length_mm");
            energy += cracks.number(k, "energy_j");
        }
        EXPECT_EQ(m[name]["cracks_tensile"].get<std::int64_t>(), tensile) << name;
        EXPECT_EQ(m[name]["cracks_shear"].get<std::int64_t>(), shear) << name;
        EXPECT_NEAR(m[name]["total_crack_length_mm"].get<double>(), length, 1e-5 * length) << name;
        EXPECT_NEAR(m[name]["crack_energy_tensile_j"].get<double>() +
                        m[name]["crack_energy_shear_j"].get<double>(),
                    energy, 1e-5 * energy + 1e-12)
            << name;
    }
    EXPECT_GE(m["initiation"]["cracks_tensile"].get<std::int64_t>() +
                  m["initiation"]["cracks_shear"].get<std::int64_t>(),
              1);
    // Open cracks and a growing wet region: apertures and saturated areas positive.
    for (const char* name : {"initiation", "breakdown", "fluid_at_boundary", "end"})
        EXPECT_GT(m[name]["mean_crack_aperture_mm"].get<double>(), 0.0) << name;
    EXPECT_GT(m["fluid_at_boundary"]["saturated_area_mm2"].get<double>(),
              m["initiation"]["saturated_area_mm2"].get<double>());

    // The confirmation: the largest fall of the borehole pressure after the peak, from the
    // time series, against the report's figure and flag (a 10 % fall confirms).
    const Table series = read_table(dir / "out" / "timeseries.csv");
    const double peak = s["breakdown_pressure_mpa"];
    const double peak_time = s["breakdown_time_s"];
    double lowest = s["final_borehole_pressure_mpa"];
    for (std::size_t k = 0; k < series.rows.size(); ++k)
        if (series.number(k, "time_s") > peak_time)
            lowest = std::min(lowest, series.number(k, "borehole_pressure_mpa"));
    const double fall = 100.0 * (1.0 - lowest / peak);
    EXPECT_NEAR(s["pressure_fall_after_peak_percent"].get<double>(), fall, 1e-6);
    EXPECT_EQ(s["breakdown_confirmed"].get<bool>(), fall > 10.0);
    EXPECT_TRUE(s["breakdown_confirmed"].get<bool>()) << "measured fall " << fall << " %";
}

// The checks of the larger steps: the semi-implicit dashpots and the pairwise-implicit
// ones at their own automatic steps against the plain lagged scheme at its small one, on
// the tiny case. The tolerances: initiation and breakdown pressures within 1 %, crack
// counts within 25 % (at least 3), the azimuth within 15 degrees. Measured on this case:
// see docs/damping-and-time-step.md.
TEST(HydrofracScenario, LargerStepDashpotSchemesGiveThePlainSchemesResults) {
    const fs::path dir = hfdem::test::scratch_directory("hydrofrac", "dashpot-schemes");
    const auto run = [&](const std::string& name, const std::string& extra) {
        fs::create_directories(dir / name);
        const Outcome outcome = run_case(dir / name, tiny_case + extra, "--quiet --no-plots");
        EXPECT_EQ(outcome.exit_code, 0) << outcome.output;
        return nlohmann::json::parse(read(dir / name / "out" / "summary.json"));
    };
    const auto lagged = run("lagged", "[damping]\nscheme = \"lagged\"\n");
    const auto number = [](const nlohmann::json& s, const char* key) {
        return s.at(key).get<double>();
    };
    for (const std::string scheme : {"semi_implicit", "pairwise_implicit"}) {
        SCOPED_TRACE(scheme);
        const auto large = run(scheme, "[damping]\nscheme = \"" + scheme + "\"\n");
        std::printf(
            "[measured] tiny hydrofrac, %s vs lagged dashpots: dt %.3e vs %.3e s (x %.2f), "
            "steps %.0f vs %.0f, initiation %.4f vs %.4f MPa, breakdown %.4f vs %.4f MPa, "
            "cracks %.0f+%.0f vs %.0f+%.0f, azimuth %.1f vs %.1f deg\n",
            scheme.c_str(), number(large, "time_step_s"), number(lagged, "time_step_s"),
            number(large, "time_step_s") / number(lagged, "time_step_s"), number(large, "steps"),
            number(lagged, "steps"), number(large, "crack_initiation_pressure_mpa"),
            number(lagged, "crack_initiation_pressure_mpa"),
            number(large, "breakdown_pressure_mpa"), number(lagged, "breakdown_pressure_mpa"),
            number(large, "cracks_tensile"), number(large, "cracks_shear"),
            number(lagged, "cracks_tensile"), number(lagged, "cracks_shear"),
            number(large, "fracture_azimuth_deg"), number(lagged, "fracture_azimuth_deg"));
        EXPECT_GT(number(large, "time_step_s"),
                  (scheme == "semi_implicit" ? 2.5 : 8.0) * number(lagged, "time_step_s"));
        for (const char* key : {"crack_initiation_pressure_mpa", "breakdown_pressure_mpa"})
            EXPECT_NEAR(number(large, key), number(lagged, key), 0.01 * number(lagged, key)) << key;
        for (const char* key : {"cracks_tensile", "cracks_shear"})
            EXPECT_NEAR(number(large, key), number(lagged, key),
                        std::max(3.0, 0.25 * number(lagged, key)))
                << key;
        const double turn = std::fmod(std::abs(number(large, "fracture_azimuth_deg") -
                                               number(lagged, "fracture_azimuth_deg")),
                                      180.0);
        // Axes: 179 and 1 degrees are 2 apart. The azimuth of a fracture of some 20 cracks
        // moves with any numerical detail (measured: semi-implicit 8.3 degrees from the
        // lagged run, pairwise 12.5; the pairwise sweep's order alone moved it by 4), so
        // 15 degrees between the schemes, and each along the larger confinement (x) as the
        // physics has it.
        EXPECT_LT(std::min(turn, 180.0 - turn), 15.0);
        for (const auto* s : {&large, &lagged}) {
            const double azimuth = std::fmod(number(*s, "fracture_azimuth_deg"), 180.0);
            EXPECT_LT(std::min(azimuth, 180.0 - azimuth), 25.0);
        }
    }
}
