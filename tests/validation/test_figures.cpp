// The figures of a run (docs/figures.md): `hfdem plot DIR` on run directories written by
// the test (with the program's own writers where it has them), and the figures made at
// the end of `hfdem run`. What is checked: which figure files exist in which formats,
// that they are images of some substance, the exit codes and the messages; not how the
// plots look.
#include "../support/run_hfdem.hpp"
#include "../support/scratch_directory.hpp"
#include "../support/text_files.hpp"
#include "../support/tiny_cases.hpp"
#include "core/constants.hpp"
#include "fracture/crack.hpp"
#include "io/table_writers.hpp"
#include "io/vtk_writer.hpp"
#include "model/particles.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using hfdem::test::read;
using hfdem::test::write;

namespace {

using hfdem::Vec2;
using hfdem::test::Outcome;
using hfdem::test::run_hfdem;

const std::vector<std::string> all_figures{
    "fracture.png",          "crack_position_vs_time.png",
    "borehole_pressure.png", "domains_before_initiation.png",
    "stress_maps.png",       "particle_size_distribution.png",
};

// The figures' file names in another format: "fracture.pdf".
std::vector<std::string> all_figures_as(const std::string& extension) {
    std::vector<std::string> names;
    for (const std::string& png : all_figures)
        names.push_back(fs::path(png).replace_extension(extension).string());
    return names;
}

// Debian's interpreter is the default one; HFDEM_PYTHON would override it.
bool plotting_available() {
    return std::system("/usr/bin/python3 -c 'import matplotlib, numpy' >/dev/null 2>&1") == 0;
}

#define REQUIRE_PLOTTING()                                                                         \
    do {                                                                                           \
        ::unsetenv("HFDEM_PYTHON");                                                                \
        if (!plotting_available())                                                                 \
            GTEST_SKIP() << "/usr/bin/python3 lacks matplotlib or numpy "                          \
                            "(scripts/install-dependencies.sh installs them)";                     \
    } while (false)

// A PNG file starts with these 8 bytes (PNG specification, section 5.2).
const std::string png_signature("\x89PNG\r\n\x1a\n", 8);

// A figure of some substance: a PNG of more than 10 kB (the axes, labels and data of any
// of these figures at 150 dpi are several times that; an empty canvas is less).
void expect_figure(const fs::path& path) {
    ASSERT_TRUE(fs::is_regular_file(path)) << path;
    const std::string bytes = read(path);
    EXPECT_EQ(bytes.substr(0, 8), png_signature) << path;
    EXPECT_GT(bytes.size(), 10'000u) << path;
}

// A PDF file starts with "%PDF-" (ISO 32000-1, section 7.5.2), an SVG file is XML with an
// <svg> element; either of some substance (> 5 kB: axes, labels and data).
void expect_document(const fs::path& path, const std::string& opening) {
    ASSERT_TRUE(fs::is_regular_file(path)) << path;
    const std::string bytes = read(path);
    if (opening == "%PDF-")
        EXPECT_EQ(bytes.substr(0, 5), opening) << path;
    else
        EXPECT_NE(bytes.substr(0, 1000).find(opening), std::string::npos) << path;
    EXPECT_GT(bytes.size(), 5'000u) << path;
}

constexpr double mm = hfdem::mm;

// The synthetic specimen: 20 x 20 mm, particles of radius 0.40-0.50 mm on a 1 mm grid,
// a borehole of radius 3 mm at the centre (10, 10) mm.
constexpr double side = 20e-3;
constexpr double hole_radius = 3e-3;
const Vec2 centre{10e-3, 10e-3};

hfdem::Particles synthetic_particles() {
    hfdem::Particles p;
    for (int j = 0; j < 20; ++j)
        for (int i = 0; i < 20; ++i) {
            const Vec2 at{(i + 0.5) * mm, (j + 0.5) * mm};
            const double r = (0.40 + 0.025 * ((7 * i + 3 * j) % 5)) * mm;
            if (std::hypot(at.x - centre.x, at.y - centre.y) - r < hole_radius)
                continue;
            p.add(at, r, 2620.0, 1.0);
        }
    return p;
}

// Domains: the grid cells between four particle centres outside the hole, and the
// borehole (the cavity) as a 16-gon. Pressure falls off from the hole; the cells within
// 2 mm of its wall are saturated.
hfdem::VtkPolyData synthetic_domains(double borehole_pressure) {
    std::vector<Vec2> corners;
    std::vector<std::int32_t> begin{0}, vertices;
    std::vector<double> pressure, saturation;
    std::vector<std::int32_t> cavity;
    const auto add_corner = [&](Vec2 v) {
        vertices.push_back(static_cast<std::int32_t>(corners.size()));
        corners.push_back(v);
    };
    for (int k = 0; k < 16; ++k) {
        const double a = 2.0 * hfdem::pi * k / 16.0;
        add_corner({centre.x + hole_radius * std::cos(a), centre.y + hole_radius * std::sin(a)});
    }
    begin.push_back(static_cast<std::int32_t>(vertices.size()));
    pressure.push_back(borehole_pressure);
    saturation.push_back(1.0);
    cavity.push_back(1);
    for (int j = 0; j < 19; ++j)
        for (int i = 0; i < 19; ++i) {
            const Vec2 middle{(i + 1.0) * mm, (j + 1.0) * mm};
            const double distance =
                std::hypot(middle.x - centre.x, middle.y - centre.y) - hole_radius;
            if (distance < 1.0 * mm)
                continue;
            for (const auto& [di, dj] : {std::pair{0, 0}, {1, 0}, {1, 1}, {0, 1}})
                add_corner({(i + di + 0.5) * mm, (j + dj + 0.5) * mm});
            begin.push_back(static_cast<std::int32_t>(vertices.size()));
            const bool wet = distance < 3.0 * mm;
            pressure.push_back(wet ? borehole_pressure * (1.0 - distance / (3.0 * mm)) : 0.0);
            saturation.push_back(wet ? 1.0 : 0.1);
            cavity.push_back(0);
        }
    hfdem::VtkPolyData data = hfdem::polygons_polydata(corners, begin, vertices);
    data.cell_data.push_back(hfdem::vtk_scalars("pressure_pa", pressure));
    data.cell_data.push_back(hfdem::vtk_scalars("saturation", saturation));
    data.cell_data.push_back(hfdem::vtk_integers("cavity", cavity));
    return data;
}

// Cracks along the x-axis from the borehole wall outwards, alternately tensile and
// shear, the first at `first` seconds, one every 0.1 ms.
hfdem::CrackCatalogue synthetic_cracks(double first) {
    hfdem::CrackCatalogue cracks;
    for (int k = 0; k < 14; ++k) {
        hfdem::Crack c;
        c.step = 1000 + 10 * k;
        c.time = first + 1e-4 * k;
        const double sense = k % 2 == 0 ? 1.0 : -1.0;
        c.position = {centre.x + sense * (hole_radius + 0.5 * mm * (k / 2 + 1)),
                      centre.y + 0.3 * mm * std::sin(k)};
        c.orientation = 0.5 * hfdem::pi;
        c.length = 0.9 * mm;
        c.mode = k % 3 == 2 ? hfdem::CrackMode::shear : hfdem::CrackMode::tensile;
        c.criterion =
            k % 3 == 2 ? hfdem::FailureCriterion::shear : hfdem::FailureCriterion::tension;
        c.energy = 0.002 * (1 + k % 5);
        c.particle_i = k;
        c.particle_j = k + 1;
        c.bond = k;
        c.borehole_pressure = 20e6;
        cracks.push_back(c);
    }
    return cracks;
}

// A stress map in the format of the run's stress_map_*.csv: a 21 x 21 grid of 1 mm,
// x fastest; Kirsch-like sigma_1 around the hole, invalid (empty) inside it.
std::string synthetic_stress_map(double far_field_mpa) {
    std::string out = "x_mm,y_mm,sigma_1_mpa,sigma_2_mpa,valid\n";
    for (int j = 0; j <= 20; ++j)
        for (int i = 0; i <= 20; ++i) {
            const double dx = i - 10.0, dy = j - 10.0;
            const double r = std::hypot(dx, dy);
            if (r < 3.0) {
                out += fmt::format("{},{},,,0\n", i, j);
                continue;
            }
            const double s1 = far_field_mpa * (1.0 + 4.5 / (r * r) * std::abs(dy) / r);
            out += fmt::format("{},{},{:.6g},{:.6g},1\n", i, j, s1, 0.5 * far_field_mpa);
        }
    return out;
}

// A hydraulic fracturing run directory: everything the figures read. Injection starts
// at t0 = 2 ms; the first crack forms at t0 + 3 ms.
struct HydrofracRun {
    fs::path dir;
    static constexpr double t0 = 2e-3;
    static constexpr double initiation = 3e-3;

    explicit HydrofracRun(const std::string& name)
        : dir(hfdem::test::scratch_directory("figures", name)) {
        nlohmann::ordered_json summary;
        summary["scenario"] = "hydrofrac";
        summary["title"] = "Synthetic hydraulic fracturing run (test fixture)";
        summary["pressurizing_rate_mpa_s"] = 10000.0;
        summary["injection_start_time_s"] = t0;
        summary["crack_initiation_pressure_mpa"] = 24.0;
        summary["crack_initiation_time_s"] = t0 + initiation; // the run's clock
        summary["crack_initiation_time_since_injection_s"] = initiation;
        summary["breakdown_pressure_mpa"] = 25.0;
        summary["breakdown_time_s"] = t0 + initiation + 1e-4;
        summary["breakdown_time_since_injection_s"] = initiation + 1e-4;
        write(dir / "summary.json", summary.dump(2) + "\n");

        std::string timeseries = "time_s,step,borehole_pressure_mpa,injected_volume_m3,"
                                 "cracks_tensile,cracks_shear\n";
        for (int k = 0; k <= 50; ++k) {
            const double t = 1e-4 * k;
            const double p = t <= initiation + 1e-4 ? 25.0 * t / (initiation + 1e-4)
                                                    : 25.0 - 6e3 * (t - initiation - 1e-4);
            const int cracks =
                t < initiation ? 0 : std::min(14, 1 + static_cast<int>((t - initiation) / 1e-4));
            timeseries += fmt::format("{:.9g},{},{:.6g},{:.6g},{},{}\n", t0 + t, 1000 + 10 * k, p,
                                      1e-6 * t, cracks - cracks / 3, cracks / 3);
        }
        write(dir / "timeseries.csv", timeseries);
        write(dir / "cracks.csv", hfdem::cracks_csv(synthetic_cracks(t0 + initiation)));
        const hfdem::Particles particles = synthetic_particles();
        write(dir / "particles.csv", hfdem::particles_csv(particles));

        fs::create_directories(dir / "snapshots");
        hfdem::PvdSeries series(dir / "snapshots.pvd");
        const auto snapshot = [&](const std::string& label, double time, double pressure) {
            const std::string p = "snapshots/" + label + "_particles.vtp";
            const std::string d = "snapshots/" + label + "_domains.vtp";
            hfdem::write_vtp(dir / p,
                             hfdem::particles_polydata(particles.position, particles.radius));
            hfdem::write_vtp(dir / d, synthetic_domains(pressure));
            series.add(time, p, 0);
            series.add(time, d, 1);
        };
        snapshot("before_injection", t0, 0.0);
        snapshot("before_initiation", t0 + initiation - 1e-5, 24e6);
        snapshot("final", t0 + 5e-3, 15e6);
        series.write();

        write(dir / "stress_map_before_injection.csv", synthetic_stress_map(10.0));
        write(dir / "stress_map_before_initiation.csv", synthetic_stress_map(14.0));
    }
};

} // namespace

TEST(Figures, HydrofracRunDirectoryGivesAllSixFigures) {
    REQUIRE_PLOTTING();
    const HydrofracRun run("hydrofrac");
    const Outcome o = run_hfdem("plot " + run.dir.string());
    ASSERT_EQ(o.exit_code, 0) << o.output;
    for (const std::string& name : all_figures)
        expect_figure(run.dir / "figures" / name);
    // The domains figure took the run's own before_initiation snapshot.
    EXPECT_EQ(o.output.find("skipped"), std::string::npos) << o.output;
    // Written atomically: no temporary file is left behind.
    for (const auto& entry : fs::directory_iterator(run.dir / "figures"))
        EXPECT_EQ(entry.path().extension(), ".png") << entry.path();
}

TEST(Figures, FormatPdfWritesEveryFigureAsPdfOnly) {
    REQUIRE_PLOTTING();
    const HydrofracRun run("pdf");
    const Outcome o = run_hfdem("plot " + run.dir.string() + " --format pdf");
    ASSERT_EQ(o.exit_code, 0) << o.output;
    for (const std::string& name : all_figures_as(".pdf"))
        expect_document(run.dir / "figures" / name, "%PDF-");
    for (const std::string& name : all_figures)
        EXPECT_FALSE(fs::exists(run.dir / "figures" / name)) << name;
}

TEST(Figures, SeveralFormatsWithoutTitlesWriteEachFigureInEach) {
    REQUIRE_PLOTTING();
    const HydrofracRun run("formats");
    const Outcome o = run_hfdem("plot " + run.dir.string() + " --format pdf,png,svg --no-titles");
    ASSERT_EQ(o.exit_code, 0) << o.output;
    for (const std::string& name : all_figures)
        expect_figure(run.dir / "figures" / name);
    for (const std::string& name : all_figures_as(".pdf"))
        expect_document(run.dir / "figures" / name, "%PDF-");
    for (const std::string& name : all_figures_as(".svg"))
        expect_document(run.dir / "figures" / name, "<svg");
    // Without titles: the run's title (each figure's first line) is in no figure. An SVG
    // holds its text as glyph paths, but names each text element after the string.
    for (const std::string& name : all_figures_as(".svg"))
        EXPECT_EQ(read(run.dir / "figures" / name).find("Synthetic hydraulic"), std::string::npos)
            << name;
}

TEST(Figures, BadFormatIsNamedWithTheAllowedOnes) {
    const HydrofracRun run("bad-format");
    const std::string allowed = "'jpg' is not a figure format; allowed: png, pdf, svg";
    const Outcome plot = run_hfdem("plot " + run.dir.string() + " --format pdf,jpg");
    EXPECT_NE(plot.exit_code, 0) << plot.output;
    EXPECT_NE(plot.output.find(allowed), std::string::npos) << plot.output;
    EXPECT_NE(plot.output.find("--format"), std::string::npos) << plot.output;
    EXPECT_FALSE(fs::exists(run.dir / "figures"));

    // hfdem run checks it before running, not after.
    const fs::path dir = hfdem::test::scratch_directory("figures", "bad-format-run");
    write(dir / "case.toml", hfdem::test::tiny_ucs);
    const Outcome ran = run_hfdem("run " + (dir / "case.toml").string() + " --quiet --out " +
                                  (dir / "out").string() + " --plot-format jpg");
    EXPECT_NE(ran.exit_code, 0) << ran.output;
    EXPECT_NE(ran.output.find(allowed), std::string::npos) << ran.output;
    EXPECT_FALSE(fs::exists(dir / "out" / "summary.json"));
}

TEST(Figures, TheScriptAloneChecksTheFormatToo) {
    REQUIRE_PLOTTING();
    const HydrofracRun run("script-format");
    const std::string command = "/usr/bin/python3 " + std::string(HFDEM_SOURCE_DIR) +
                                "/python/hfdem_plot.py" + " " + run.dir.string() +
                                " --format svg,gif 2>&1";
    FILE* pipe = popen(command.c_str(), "r");
    std::string output;
    char buffer[4096];
    while (std::fgets(buffer, sizeof buffer, pipe))
        output += buffer;
    const int status = pclose(pipe);
    EXPECT_EQ(WEXITSTATUS(status), 2) << output; // the script's usage error
    EXPECT_NE(output.find("--format: 'gif' is not a figure format; allowed: png, pdf, svg"),
              std::string::npos)
        << output;
}

TEST(Figures, WithoutBeforeInitiationTheLastSnapshotBeforeTheFirstCrackIsUsed) {
    REQUIRE_PLOTTING();
    const HydrofracRun run("fallback");
    // A run of today's hydrofrac scenario: before_injection and final only.
    std::string pvd = read(run.dir / "snapshots.pvd");
    std::string kept;
    std::istringstream lines(pvd);
    for (std::string line; std::getline(lines, line);)
        if (line.find("before_initiation") == std::string::npos)
            kept += line + "\n";
    write(run.dir / "snapshots.pvd", kept);
    fs::remove(run.dir / "stress_map_before_initiation.csv");
    const Outcome o = run_hfdem("plot " + run.dir.string());
    ASSERT_EQ(o.exit_code, 0) << o.output;
    expect_figure(run.dir / "figures" / "domains_before_initiation.png");
    // One panel, the other named as missing.
    expect_figure(run.dir / "figures" / "stress_maps.png");
    EXPECT_NE(o.output.find("stress_map_before_initiation.csv is missing"), std::string::npos)
        << o.output;
}

namespace {

// A platen test (UCS, Brazilian) has no borehole nor injection: its figures are the
// stress-strain curve and the cracking against strain, besides the crack map and the
// particle sizes; the hydrofrac figures are not even attempted.
const std::vector<std::string> platen_figures{"fracture", "stress_strain", "cracks_vs_strain",
                                              "particle_size_distribution"};
const std::vector<std::string> hydrofrac_only_figures{"crack_position_vs_time", "borehole_pressure",
                                                      "domains_before_initiation", "stress_maps"};

// A run of a tiny case without its figures, in DIR/out; DIR/out.
fs::path tiny_run_without_figures(const std::string& name, const std::string& case_text) {
    const fs::path dir = hfdem::test::scratch_directory("figures", name);
    write(dir / "case.toml", case_text);
    const fs::path out = dir / "out";
    const Outcome o = run_hfdem("run " + (dir / "case.toml").string() + " --quiet --threads 1 " +
                                "--no-plots --out " + out.string());
    EXPECT_EQ(o.exit_code, 0) << o.output;
    return out;
}

// `hfdem plot --format pdf,png` of a platen test's run directory gives its figures in both
// formats, no hydrofrac figure, and no line about one; a hydrofrac figure of an earlier
// plotting is removed.
void expect_platen_figures(const fs::path& run) {
    fs::create_directories(run / "figures");
    write(run / "figures" / "crack_position_vs_time.png", "of an earlier plotting");
    const Outcome o = run_hfdem("plot " + run.string() + " --format pdf,png");
    ASSERT_EQ(o.exit_code, 0) << o.output;
    for (const std::string& stem : platen_figures) {
        expect_figure(run / "figures" / (stem + ".png"));
        expect_document(run / "figures" / (stem + ".pdf"), "%PDF-");
    }
    for (const std::string& stem : hydrofrac_only_figures) {
        for (const char* extension : {".png", ".pdf", ".svg"})
            EXPECT_FALSE(fs::exists(run / "figures" / (stem + extension))) << stem << extension;
        EXPECT_EQ(o.output.find(stem), std::string::npos) << o.output;
    }
    EXPECT_EQ(o.output.find("skipped"), std::string::npos) << o.output;
    EXPECT_EQ(o.output.find("warning"), std::string::npos) << o.output;
}

} // namespace

TEST(Figures, UcsRunGivesStressStrainAndCracksAgainstStrain) {
    REQUIRE_PLOTTING();
    expect_platen_figures(tiny_run_without_figures("ucs", hfdem::test::tiny_ucs));
}

TEST(Figures, BrazilianRunGivesStressStrainAndCracksAgainstStrain) {
    REQUIRE_PLOTTING();
    expect_platen_figures(tiny_run_without_figures("brazilian", hfdem::test::tiny_brazilian));
}

TEST(Figures, PlatenTimeseriesWithoutAColumnIsNamed) {
    REQUIRE_PLOTTING();
    const fs::path dir = hfdem::test::scratch_directory("figures", "ucs-column");
    write(dir / "summary.json", R"({"scenario": "ucs", "title": "Synthetic UCS run"})");
    write(dir / "timeseries.csv", "step,time_s,axial_strain,platen_force_n,axial_stress_mpa\n"
                                  "0,0,0,0,0\n100,0.001,0.001,5e5,50\n200,0.002,0.002,8e5,80\n");
    write(dir / "cracks.csv", hfdem::cracks_csv(synthetic_cracks(1.5e-3)));
    write(dir / "particles.csv", hfdem::particles_csv(synthetic_particles()));
    const Outcome o = run_hfdem("plot " + dir.string());
    EXPECT_NE(o.exit_code, 0) << o.output;
    EXPECT_NE(o.output.find("stress_strain.png not made: timeseries.csv: no column "
                            "'lateral_strain'"),
              std::string::npos)
        << o.output;
    // The other figures are still made (cracks_vs_strain does not read that column); no
    // hydrofrac one is tried.
    expect_figure(dir / "figures" / "cracks_vs_strain.png");
    expect_figure(dir / "figures" / "fracture.png");
    expect_figure(dir / "figures" / "particle_size_distribution.png");
    for (const std::string& stem : hydrofrac_only_figures)
        EXPECT_EQ(o.output.find(stem), std::string::npos) << o.output;
}

TEST(Figures, EmptyDirectoryIsNotAnError) {
    REQUIRE_PLOTTING();
    const fs::path dir = hfdem::test::scratch_directory("figures", "empty");
    const Outcome o = run_hfdem("plot " + dir.string() + " --quiet");
    EXPECT_EQ(o.exit_code, 0) << o.output;
    EXPECT_EQ(o.output, ""); // --quiet: no lines at all
    for (const std::string& name : all_figures)
        EXPECT_FALSE(fs::exists(dir / "figures" / name)) << name;
}

TEST(Figures, MalformedCracksFileIsAnErrorNamingFileAndColumn) {
    REQUIRE_PLOTTING();
    const HydrofracRun run("malformed");
    std::string cracks = read(run.dir / "cracks.csv");
    // The x_mm field of the first crack (the fourth field of line 2) becomes text.
    std::size_t at = cracks.find('\n') + 1;
    for (int field = 0; field < 3; ++field)
        at = cracks.find(',', at) + 1;
    cracks.replace(at, cracks.find(',', at) - at, "twelve");
    write(run.dir / "cracks.csv", cracks);
    const Outcome o = run_hfdem("plot " + run.dir.string());
    EXPECT_NE(o.exit_code, 0) << o.output;
    EXPECT_NE(o.output.find("cracks.csv line 2: column 'x_mm': 'twelve' is not a number"),
              std::string::npos)
        << o.output;
    // The figures that do not read cracks.csv are still made.
    expect_figure(run.dir / "figures" / "borehole_pressure.png");
    expect_figure(run.dir / "figures" / "particle_size_distribution.png");
    EXPECT_FALSE(fs::exists(run.dir / "figures" / "fracture.png"));
}

TEST(Figures, MissingColumnIsNamed) {
    REQUIRE_PLOTTING();
    const HydrofracRun run("column");
    write(run.dir / "particles.csv", "id,x_mm,y_mm\n0,1,1\n");
    const Outcome o = run_hfdem("plot " + run.dir.string());
    EXPECT_NE(o.exit_code, 0) << o.output;
    EXPECT_NE(o.output.find("particles.csv: no column 'radius_mm'"), std::string::npos) << o.output;
}

TEST(Figures, MissingInterpreterIsNamedWithTheInstallScript) {
    const HydrofracRun run("interpreter");
    ::setenv("HFDEM_PYTHON", "/nonexistent/python3", 1);
    const Outcome o = run_hfdem("plot " + run.dir.string());
    ::unsetenv("HFDEM_PYTHON");
    EXPECT_NE(o.exit_code, 0) << o.output;
    EXPECT_NE(o.output.find("/nonexistent/python3"), std::string::npos) << o.output;
    EXPECT_NE(o.output.find("scripts/install-dependencies.sh"), std::string::npos) << o.output;
}

TEST(Figures, RunMakesThemUnlessNoPlotsAndAPlotFailureIsOnlyAWarning) {
    REQUIRE_PLOTTING();
    const fs::path dir = hfdem::test::scratch_directory("figures", "run");
    write(dir / "case.toml", hfdem::test::tiny_ucs);
    const std::string run = "run " + (dir / "case.toml").string() + " --quiet --out ";

    const Outcome plotted = run_hfdem(run + (dir / "plotted").string());
    ASSERT_EQ(plotted.exit_code, 0) << plotted.output;
    expect_figure(dir / "plotted" / "figures" / "fracture.png");
    expect_figure(dir / "plotted" / "figures" / "particle_size_distribution.png");
    // --quiet stays quiet: stdout holds the summary JSON, nothing else is printed.
    EXPECT_TRUE(nlohmann::json::accept(plotted.output)) << plotted.output;

    const Outcome plain = run_hfdem(run + (dir / "plain").string() + " --no-plots");
    ASSERT_EQ(plain.exit_code, 0) << plain.output;
    EXPECT_FALSE(fs::exists(dir / "plain" / "figures"));
    // The same report either way.
    for (const char* name : {"cracks.csv", "timeseries.csv", "particles.csv"})
        EXPECT_EQ(read(dir / "plotted" / name), read(dir / "plain" / name)) << name;

    ::setenv("HFDEM_PYTHON", "/nonexistent/python3", 1);
    const Outcome failed = run_hfdem(run + (dir / "failed").string());
    ::unsetenv("HFDEM_PYTHON");
    EXPECT_EQ(failed.exit_code, 0) << failed.output;
    EXPECT_NE(failed.output.find("warning: figures not made"), std::string::npos) << failed.output;
    EXPECT_EQ(read(dir / "failed" / "cracks.csv"), read(dir / "plain" / "cracks.csv"));
    EXPECT_TRUE(fs::is_regular_file(dir / "failed" / "summary.json"));

    // --overwrite with --no-plots leaves no figures of the run it replaced.
    const Outcome replaced =
        run_hfdem(run + (dir / "plotted").string() + " --overwrite --no-plots");
    ASSERT_EQ(replaced.exit_code, 0) << replaced.output;
    EXPECT_FALSE(fs::exists(dir / "plotted" / "figures"));
}
