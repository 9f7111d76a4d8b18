// `hfdem cases`: the comparison table from the cases' summaries, a batch of two tiny
// hydrofrac cases run as child processes two at a time, the rerun that skips them, the
// table rebuilt from finished runs, and the refusal of unknown case names. Also the 12
// reference case files: each loads, and they differ only where the spec says.

#include "../support/run_hfdem.hpp"
#include "../support/scratch_directory.hpp"
#include "../support/text_files.hpp"
#include "../support/tiny_cases.hpp"
#include "io/case_config.hpp"
#include "io/checkpoint.hpp"
#include "scenarios/case_batch.hpp"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using hfdem::test::Outcome;
using hfdem::test::read;
using hfdem::test::run_hfdem;
using hfdem::test::tiny_batch_case;
using hfdem::test::write;

namespace {

std::vector<std::string> lines(const std::string& text) {
    std::vector<std::string> out;
    std::stringstream s(text);
    std::string line;
    while (std::getline(s, line))
        out.push_back(line);
    return out;
}

} // namespace

TEST(CaseBatchTable, FromSyntheticSummaries) {
    const fs::path out = hfdem::test::scratch_directory("case-batch", "table");
    // A finished case with every value.
    write(out / "A1-low" / "summary.json", R"({"scenario": "hydrofrac", "particles": 6512,
        "crack_initiation_pressure_mpa": 12.5, "breakdown_pressure_mpa": 17.25,
        "breakdown_confirmed": true, "fluid_at_boundary_time_since_injection_s": 0.0255,
        "mean_crack_aperture_at_boundary_mm": 0.00625, "cracks_tensile": 30, "cracks_shear": 10, "tensile_percent": 75.0,
        "total_crack_length_mm": 61.5, "fracture_azimuth_deg": 3.25, "wall_time_s": 1234.5,
        "interrupted": false, "stop_reason": "crack at the specimen's edge"})");
    // A finished case without any crack: initiation and azimuth are null.
    write(out / "B1-high" / "summary.json", R"({"particles": 18003,
        "crack_initiation_pressure_mpa": null, "breakdown_pressure_mpa": 40.0,
        "breakdown_confirmed": false, "fluid_at_boundary_time_since_injection_s": null,
        "mean_crack_aperture_at_boundary_mm": null, "cracks_tensile": 0, "cracks_shear": 0, "tensile_percent": null,
        "total_crack_length_mm": 0.0, "fracture_azimuth_deg": null, "wall_time_s": 20.0,
        "interrupted": false, "stop_reason": "max_time_s reached"})");
    // A failed case: no summary, the batch's record of the child's exit.
    write(out / "A2-low" / "batch.json",
          R"({"case": "A2-low", "exit_code": 3, "error": "hfdem: run stopped: unstable, step 7"})");
    // An interrupted case: a partial report.
    write(out / "A3-low" / "summary.json",
          R"({"particles": 6400, "interrupted": true, "stop_reason": "SIGINT"})");

    EXPECT_TRUE(hfdem::case_finished(out / "A1-low"));
    EXPECT_TRUE(hfdem::case_finished(out / "B1-high"));
    EXPECT_FALSE(hfdem::case_finished(out / "A2-low"));
    EXPECT_FALSE(hfdem::case_finished(out / "A3-low"));
    EXPECT_EQ(hfdem::cases_in_output(out),
              (std::vector<std::string>{"A1-low", "A2-low", "A3-low", "B1-high"}));

    const auto rows = hfdem::write_comparison(
        out, {{"A1-low", {}}, {"B1-high", {}}, {"A2-low", {}}, {"A3-low", {}}, {"X", {}}});
    ASSERT_EQ(rows.size(), 5u);
    EXPECT_EQ(rows[0].status, hfdem::CaseStatus::finished);
    EXPECT_EQ(*rows[0].particles, 6512);
    EXPECT_DOUBLE_EQ(*rows[0].initiation_pressure_mpa, 12.5);
    EXPECT_DOUBLE_EQ(*rows[0].breakdown_pressure_mpa, 17.25);
    EXPECT_EQ(*rows[0].cracks_tensile, 30);
    EXPECT_EQ(*rows[0].cracks_shear, 10);
    EXPECT_TRUE(*rows[0].breakdown_confirmed);
    EXPECT_DOUBLE_EQ(*rows[0].fluid_at_boundary_time_since_injection_s, 0.0255);
    EXPECT_DOUBLE_EQ(*rows[0].mean_crack_aperture_at_boundary_mm, 0.00625);
    EXPECT_FALSE(*rows[1].breakdown_confirmed);
    EXPECT_FALSE(rows[1].mean_crack_aperture_at_boundary_mm.has_value());
    EXPECT_FALSE(rows[1].initiation_pressure_mpa.has_value());
    EXPECT_FALSE(rows[1].fracture_azimuth_deg.has_value());
    EXPECT_EQ(rows[2].status, hfdem::CaseStatus::failed);
    EXPECT_NE(rows[2].failure.find("exit 3"), std::string::npos) << rows[2].failure;
    EXPECT_NE(rows[2].failure.find("unstable, step 7"), std::string::npos) << rows[2].failure;
    EXPECT_EQ(rows[3].status, hfdem::CaseStatus::interrupted);
    EXPECT_EQ(rows[4].status, hfdem::CaseStatus::not_run);

    const auto csv = lines(read(out / "comparison.csv"));
    ASSERT_EQ(csv.size(), 6u);
    EXPECT_EQ(csv[0], "case,status,particles,initiation_pressure_mpa,breakdown_pressure_mpa,"
                      "breakdown_confirmed,cracks_tensile,cracks_shear,tensile_percent,"
                      "total_crack_length_mm,fracture_azimuth_deg,"
                      "fluid_at_boundary_time_since_injection_s,mean_crack_aperture_at_boundary_"
                      "mm,wall_time_s,stop_reason,failure");
    EXPECT_EQ(csv[1], "A1-low,finished,6512,12.5,17.25,true,30,10,75,61.5,3.25,0.0255,0.00625,"
                      "1234.5,crack at the specimen's edge,");
    EXPECT_EQ(csv[2], "B1-high,finished,18003,,40,false,0,0,,0,,,,20,max_time_s reached,");
    // The failure's message holds a comma: quoted.
    EXPECT_EQ(csv[3],
              "A2-low,failed,,,,,,,,,,,,,,\"exit 3: hfdem: run stopped: unstable, step 7\"");
    EXPECT_EQ(csv[5], "X,not run,,,,,,,,,,,,,,");

    const std::string md = read(out / "comparison.md");
    EXPECT_NE(md.find("| A1-low | finished | 6512 | 12.50 | 17.25 | yes | 30 | 10 | 75.0 | 61.5 | "
                      "3.2 | 25.50 | 6.25 | 1234.5 | crack at the specimen's edge |"),
              std::string::npos)
        << md;
    EXPECT_NE(md.find("| B1-high | finished | 18003 | - | 40.00 | no | 0 | 0 | - | 0.0 | - | - | - "
                      "| 20.0 |"),
              std::string::npos)
        << md;
    EXPECT_NE(md.find("| A2-low | failed: exit 3: hfdem: run stopped: unstable, step 7 |"),
              std::string::npos)
        << md;
}

TEST(CaseBatchTable, SelectsNamedCasesAndRefusesUnknownOnes) {
    const std::vector<hfdem::BatchCase> all = {{"A1-low", "a"}, {"A1-high", "b"}, {"B1-low", "c"}};
    EXPECT_EQ(hfdem::select_cases(all, {}).size(), 3u);
    const auto chosen = hfdem::select_cases(all, hfdem::split_case_names("B1-low, A1-low,"));
    ASSERT_EQ(chosen.size(), 2u);
    EXPECT_EQ(chosen[0].name, "A1-low"); // in the order of the folder
    EXPECT_EQ(chosen[1].name, "B1-low");
    try {
        hfdem::select_cases(all, {"A1-low", "C9-low"});
        FAIL() << "an unknown name was accepted";
    } catch (const hfdem::BatchError& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find("'C9-low'"), std::string::npos) << message;
        EXPECT_NE(message.find("A1-low, A1-high, B1-low"), std::string::npos) << message;
    }
}

TEST(CaseBatchCli, TwoTinyCasesRunTwoAtATimeThenAreSkipped) {
    const fs::path dir = hfdem::test::scratch_directory("case-batch", "run");
    write(dir / "cases" / "tiny-1.toml", tiny_batch_case(1, 24.0, "max_time_s = 0.001\n"));
    write(dir / "cases" / "tiny-2.toml", tiny_batch_case(2, 24.0, "max_time_s = 0.001\n"));
    const fs::path out = dir / "out";
    const std::string args =
        "cases --out " + out.string() + " --cases-dir " + (dir / "cases").string() + " --jobs 2";
    const Outcome o = run_hfdem(args + " --quiet");
    ASSERT_EQ(o.exit_code, 0) << o.output;

    for (const char* name : {"tiny-1", "tiny-2"}) {
        EXPECT_TRUE(hfdem::case_finished(out / name)) << name;
        const auto record = nlohmann::json::parse(read(out / name / "batch.json"));
        EXPECT_EQ(record["exit_code"], 0);
        EXPECT_EQ(record["threads"], 1); // the default with --jobs 2
        const auto summary = nlohmann::json::parse(read(out / name / "summary.json"));
        EXPECT_EQ(summary["threads"], 1);
    }
    // The snapshots are binary unless --ascii-vtk is given.
    EXPECT_NE(read(out / "tiny-1" / "snapshots" / "final_particles.vtp")
                  .find("compressor=\"vtkZLibDataCompressor\""),
              std::string::npos);
    // The one input that differs between the two cases (the seed) is a column.
    const auto csv = lines(read(out / "comparison.csv"));
    ASSERT_EQ(csv.size(), 3u) << read(out / "comparison.csv");
    EXPECT_EQ(csv[0].rfind("case,specimen.seed,status,", 0), 0u) << csv[0];
    EXPECT_EQ(csv[1].rfind("tiny-1,1,finished,", 0), 0u) << csv[1];
    EXPECT_EQ(csv[2].rfind("tiny-2,2,finished,", 0), 0u) << csv[2];
    // Each run keeps its resolved case, which loads back to the case it ran.
    for (const char* name : {"tiny-1", "tiny-2"}) {
        const hfdem::CaseConfig original =
            hfdem::load_case_file((dir / "cases" / (std::string(name) + ".toml")).string());
        const hfdem::CaseConfig resolved =
            hfdem::load_case_file((out / name / "case.toml").string());
        EXPECT_EQ(hfdem::case_fingerprint(resolved), hfdem::case_fingerprint(original)) << name;
        const auto summary = nlohmann::json::parse(read(out / name / "summary.json"));
        EXPECT_EQ(summary["inputs"]["specimen.seed"], name[5] - '0') << name;
        EXPECT_EQ(summary["inputs"]["rock.young_modulus_gpa"].get<double>(),
                  original.rock.young_modulus / 1e9)
            << name;
    }
    const std::string md = read(out / "comparison.md");
    EXPECT_NE(md.find("| tiny-1 | finished |"), std::string::npos) << md;
    EXPECT_NE(md.find("| tiny-2 | finished |"), std::string::npos) << md;
    // The two packings differ (seeds 1 and 2), so the batch ran both cases.
    const auto s1 = nlohmann::json::parse(read(out / "tiny-1" / "summary.json"));
    const auto s2 = nlohmann::json::parse(read(out / "tiny-2" / "summary.json"));
    EXPECT_GT(s1["particles"].get<int>(), 100);
    EXPECT_NE(s1["porosity"], s2["porosity"]);

    // A rerun skips both: their reports stay as they were.
    const std::string summary_before = read(out / "tiny-1" / "summary.json");
    const Outcome again = run_hfdem(args);
    ASSERT_EQ(again.exit_code, 0) << again.output;
    EXPECT_NE(again.output.find("tiny-1: finished before, skipped"), std::string::npos)
        << again.output;
    EXPECT_NE(again.output.find("tiny-2: finished before, skipped"), std::string::npos)
        << again.output;
    EXPECT_EQ(read(out / "tiny-1" / "summary.json"), summary_before);

    // The table again from the finished runs alone, with and without --only.
    fs::remove(out / "comparison.md");
    fs::remove(out / "comparison.csv");
    const Outcome table = run_hfdem("cases --table-only --quiet --out " + out.string());
    ASSERT_EQ(table.exit_code, 0) << table.output;
    EXPECT_EQ(lines(read(out / "comparison.csv")), csv);
    EXPECT_NE(table.output.find("| tiny-2 | finished |"), std::string::npos) << table.output;
    const Outcome one = run_hfdem("cases --table-only --quiet --only tiny-2 --out " + out.string());
    ASSERT_EQ(one.exit_code, 0) << one.output;
    EXPECT_EQ(lines(read(out / "comparison.csv")).size(), 2u);

    // An unfinished case (its summary removed) is run again, the finished one skipped.
    fs::remove(out / "tiny-2" / "summary.json");
    const Outcome resume = run_hfdem(args);
    ASSERT_EQ(resume.exit_code, 0) << resume.output;
    EXPECT_NE(resume.output.find("tiny-1: finished before, skipped"), std::string::npos)
        << resume.output;
    EXPECT_NE(resume.output.find("tiny-2: started"), std::string::npos) << resume.output;
    EXPECT_TRUE(hfdem::case_finished(out / "tiny-2"));
}

// hfdem sweep: the factorial of two keys' values as four resolved cases, run as a batch;
// the comparison's first columns are the two keys, and each case holds its values.
// One factor at a time: the base case and one case per value. A second call skips all.
TEST(CaseSweepCli, FactorialAndOneAtATimeStudiesOfATinyCase) {
    const fs::path dir = hfdem::test::scratch_directory("case-sweep", "run");
    write(dir / "tiny.toml", tiny_batch_case(1, 24.0, "max_time_s = 0.001\n"));
    const std::string base = "sweep " + (dir / "tiny.toml").string() + " --jobs 2 --quiet";
    const fs::path out = dir / "factorial";
    const std::string args = base + " --out " + out.string() +
                             " --vary fluid.viscosity_pa_s=1e-4,0.01"
                             " --vary injection.pressurizing_rate_mpa_s=20000,40000";
    const Outcome o = run_hfdem(args);
    ASSERT_EQ(o.exit_code, 0) << o.output;
    const auto csv = lines(read(out / "comparison.csv"));
    ASSERT_EQ(csv.size(), 5u) << read(out / "comparison.csv");
    EXPECT_EQ(
        csv[0].rfind("case,fluid.viscosity_pa_s,injection.pressurizing_rate_mpa_s,status,", 0), 0u)
        << csv[0];
    const std::vector<std::string> expected = {
        "tiny-viscosity_pa_s=1e-4-pressurizing_rate_mpa_s=20000,0.0001,20000.0,finished,",
        "tiny-viscosity_pa_s=1e-4-pressurizing_rate_mpa_s=40000,0.0001,40000.0,finished,",
        "tiny-viscosity_pa_s=0.01-pressurizing_rate_mpa_s=20000,0.01,20000.0,finished,",
        "tiny-viscosity_pa_s=0.01-pressurizing_rate_mpa_s=40000,0.01,40000.0,finished,"};
    for (std::size_t k = 0; k < expected.size(); ++k)
        EXPECT_EQ(csv[k + 1].rfind(expected[k], 0), 0u) << csv[k + 1];
    // The case files are resolved cases of the base with the two keys set.
    const hfdem::CaseConfig c = hfdem::load_case_file(
        (out / "cases" / "tiny-viscosity_pa_s=0.01-pressurizing_rate_mpa_s=40000.toml").string());
    EXPECT_EQ(c.fluid.fluid.viscosity, 0.01);
    EXPECT_EQ(c.injection.pressurizing_rate, 40000e6);
    const Outcome again = run_hfdem(args);
    ASSERT_EQ(again.exit_code, 0) << again.output;
    EXPECT_EQ(lines(read(out / "comparison.csv")), csv);

    const fs::path one = dir / "one-at-a-time";
    const Outcome o2 = run_hfdem(base + " --out " + one.string() +
                                 " --one-at-a-time --vary fluid.viscosity_pa_s=0.01"
                                 " --vary injection.pressurizing_rate_mpa_s=40000");
    ASSERT_EQ(o2.exit_code, 0) << o2.output;
    const auto csv2 = lines(read(one / "comparison.csv"));
    ASSERT_EQ(csv2.size(), 4u) << read(one / "comparison.csv");
    EXPECT_EQ(csv2[1].rfind("tiny,0.0001,20000.0,finished,", 0), 0u) << csv2[1];
    EXPECT_EQ(csv2[2].rfind("tiny-viscosity_pa_s=0.01,0.01,20000.0,finished,", 0), 0u) << csv2[2];
    EXPECT_EQ(csv2[3].rfind("tiny-pressurizing_rate_mpa_s=40000,0.0001,40000.0,finished,", 0), 0u)
        << csv2[3];
    // A value the schema refuses stops the study before anything runs, naming the key.
    const Outcome bad =
        run_hfdem(base + " --out " + (dir / "bad").string() + " --vary fluid.viscosity_pa_s=-1");
    EXPECT_EQ(bad.exit_code, 2) << bad.output;
    EXPECT_NE(bad.output.find("fluid.viscosity_pa_s"), std::string::npos) << bad.output;
    EXPECT_FALSE(fs::exists(dir / "bad" / "cases"));
}

TEST(CaseBatchCli, AFailedCaseIsInTheTableWithItsFailure) {
    const fs::path dir = hfdem::test::scratch_directory("case-batch", "failed");
    // Valid TOML, but no hydrofrac case: `hfdem run` refuses it with exit code 2.
    write(dir / "cases" / "broken.toml", "scenario = \"hydrofrac\"\n");
    const fs::path out = dir / "out";
    const Outcome o = run_hfdem("cases --quiet --out " + out.string() + " --cases-dir " +
                                (dir / "cases").string());
    EXPECT_EQ(o.exit_code, 3) << o.output;
    const auto csv = lines(read(out / "comparison.csv"));
    ASSERT_EQ(csv.size(), 2u);
    EXPECT_EQ(csv[1].rfind("broken,failed,", 0), 0u) << csv[1];
    EXPECT_NE(csv[1].find("exit 2"), std::string::npos) << csv[1];
    EXPECT_NE(csv[1].find("missing required key"), std::string::npos) << csv[1];
}

// --ascii-vtk reaches the child runs: their snapshots are text, not binary.
TEST(CaseBatchCli, AsciiVtkIsPassedToTheRuns) {
    const fs::path dir = hfdem::test::scratch_directory("case-batch", "ascii-vtk");
    write(dir / "cases" / "tiny-1.toml", tiny_batch_case(1, 24.0, "max_time_s = 0.001\n"));
    const fs::path out = dir / "out";
    const Outcome o = run_hfdem("cases --quiet --ascii-vtk --out " + out.string() +
                                " --cases-dir " + (dir / "cases").string());
    ASSERT_EQ(o.exit_code, 0) << o.output;
    const std::string particles = read(out / "tiny-1" / "snapshots" / "final_particles.vtp");
    EXPECT_NE(particles.find("format=\"ascii\""), std::string::npos);
    EXPECT_EQ(particles.find("<AppendedData"), std::string::npos);
}

TEST(CaseBatchCli, UnknownOnlyNameFailsWithTheList) {
    const fs::path out = hfdem::test::scratch_directory("case-batch", "unknown") / "out";
    const Outcome o =
        run_hfdem("cases --out " + out.string() + " --cases-dir " + std::string(HFDEM_SOURCE_DIR) +
                  "/examples/reference --only A1-low,Z9-low");
    EXPECT_EQ(o.exit_code, 2) << o.output;
    EXPECT_NE(o.output.find("'Z9-low'"), std::string::npos) << o.output;
    EXPECT_NE(o.output.find("A1-high, A1-low, A2-high, A2-low, A3-high, A3-low, B1-high, "
                            "B1-low, B2-high, B2-low, B3-high, B3-low"),
              std::string::npos)
        << o.output;
    EXPECT_FALSE(fs::exists(out)); // nothing ran, nothing written
}

TEST(ReferenceCases, TwelveCasesDifferOnlyInModelPackingAndFluid) {
    const fs::path dir = fs::path(HFDEM_SOURCE_DIR) / "examples" / "reference";
    std::set<std::uint64_t> seeds_a, seeds_b;
    int count = 0;
    for (const char* model : {"A", "B"})
        for (int packing = 1; packing <= 3; ++packing)
            for (const char* fluid : {"low", "high"}) {
                const std::string name = std::string(model) + std::to_string(packing) + "-" + fluid;
                const hfdem::CaseConfig c =
                    hfdem::load_case_file((dir / (name + ".toml")).string());
                ++count;
                const bool a = std::string(model) == "A";
                EXPECT_EQ(c.scenario, hfdem::ScenarioKind::hydrofrac) << name;
                EXPECT_EQ(c.packing.seed, static_cast<std::uint64_t>(packing)) << name;
                (a ? seeds_a : seeds_b).insert(c.packing.seed);
                EXPECT_DOUBLE_EQ(c.packing.radius_min, 0.5e-3) << name;
                EXPECT_DOUBLE_EQ(c.packing.radius_max, a ? 2.5e-3 : 1.0e-3) << name;
                EXPECT_DOUBLE_EQ(c.rock.young_modulus, a ? 66e9 : 84e9) << name;
                EXPECT_DOUBLE_EQ(c.rock.stiffness_ratio, a ? 0.55 : 0.7) << name;
                EXPECT_DOUBLE_EQ(c.rock.tensile_strength, a ? 15.8e6 : 21e6) << name;
                EXPECT_DOUBLE_EQ(c.rock.shear_strength, a ? 157.5e6 : 249e6) << name;
                EXPECT_DOUBLE_EQ(c.fluid.channel.zero_load_aperture, a ? 7.028e-7 : 5.775e-7)
                    << name;
                EXPECT_DOUBLE_EQ(c.fluid.fluid.viscosity, std::string(fluid) == "low" ? 1e-4 : 0.1)
                    << name;
                EXPECT_DOUBLE_EQ(c.fluid.fluid.bulk_modulus, 2e9) << name;
                EXPECT_DOUBLE_EQ(c.confinement.stress_x, 10e6) << name;
                EXPECT_DOUBLE_EQ(c.confinement.stress_y, 5e6) << name;
                // The same rate for all 12, the source's (docs/hydrofrac.md), with the
                // density scaling the sensitivity study validated at it.
                EXPECT_DOUBLE_EQ(c.time.density_scaling, 100.0) << name;
                EXPECT_DOUBLE_EQ(c.injection.pressurizing_rate, 100e6) << name;
            }
    EXPECT_EQ(count, 12);
    EXPECT_EQ(seeds_a.size(), 3u);
    EXPECT_EQ(seeds_b.size(), 3u);
}

TEST(ReferenceCases, TheQuickstartIsASmallHydrofracCaseAndTheUcsOneIsKept) {
    const fs::path dir = fs::path(HFDEM_SOURCE_DIR) / "examples";
    const hfdem::CaseConfig quick = hfdem::load_case_file((dir / "quickstart.toml").string());
    EXPECT_EQ(quick.scenario, hfdem::ScenarioKind::hydrofrac);
    EXPECT_DOUBLE_EQ(quick.confinement.stress_x, 10e6);
    EXPECT_DOUBLE_EQ(quick.confinement.stress_y, 5e6);
    const hfdem::CaseConfig ucs = hfdem::load_case_file((dir / "ucs-small.toml").string());
    EXPECT_EQ(ucs.scenario, hfdem::ScenarioKind::ucs);
}
