// The command line as a user meets it: exit codes, messages, files written.
#include "../support/run_hfdem.hpp"
#include "../support/scratch_directory.hpp"
#include "../support/tiny_cases.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {
using hfdem::test::Outcome;
using hfdem::test::run_hfdem;

fs::path scratch(const std::string& name) {
    return hfdem::test::scratch_directory("cli", name);
}

void write(const fs::path& path, const std::string& text) {
    std::ofstream(path) << text;
}

using hfdem::test::tiny_ucs;
} // namespace

TEST(Cli, VersionPrintsTheVersion) {
    const Outcome o = run_hfdem("--version");
    EXPECT_EQ(o.exit_code, 0);
    EXPECT_NE(o.output.find("hfdem 0."), std::string::npos);
}

TEST(Cli, CheckRefusesAnUnknownKeyWithExitCode2) {
    const fs::path dir = scratch("check");
    write(dir / "bad.toml", std::string(tiny_ucs) + "[rock]\nyoung_modulus_gp = 60\n");
    const Outcome o = run_hfdem("check " + (dir / "bad.toml").string());
    EXPECT_EQ(o.exit_code, 2);
    EXPECT_NE(o.output.find("young_modulus_gp"), std::string::npos) << o.output;
    EXPECT_NE(o.output.find("young_modulus_gpa"), std::string::npos) << o.output;
}

TEST(Cli, BadInputWritesNothing) {
    const fs::path dir = scratch("nothing");
    write(dir / "bad.toml", "scenario = \"ucs\"\n");
    const Outcome o =
        run_hfdem("run " + (dir / "bad.toml").string() + " --out " + (dir / "out").string());
    EXPECT_EQ(o.exit_code, 2);
    EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(Cli, RunWritesTheReportAndRefusesANonEmptyDirectory) {
    const fs::path dir = scratch("run");
    write(dir / "case.toml", tiny_ucs);
    const std::string args =
        "run " + (dir / "case.toml").string() + " --quiet --out " + (dir / "out").string();
    const Outcome o = run_hfdem(args);
    ASSERT_EQ(o.exit_code, 0) << o.output;
    for (const char* name :
         {"summary.json", "timeseries.csv", "cracks.csv", "particles.csv", "bonds.csv",
          "snapshots.pvd", "snapshots/peak_particles.vtp", "snapshots/final_particles.vtp"})
        EXPECT_TRUE(fs::exists(dir / "out" / name)) << name;
    nlohmann::json summary;
    std::ifstream(dir / "out" / "summary.json") >> summary;
    for (const char* key : {"scenario", "particles", "bonds", "porosity", "steps", "time_step_s",
                            "simulated_time_s", "wall_time_s", "threads", "ucs_mpa",
                            "specimen_young_modulus_gpa", "specimen_poisson_ratio",
                            "specimen_young_modulus_gauge_gpa", "specimen_poisson_ratio_gauge",
                            "gauge_region_particles", "cracks_tensile", "cracks_shear"})
        EXPECT_TRUE(summary.contains(key)) << key;
    EXPECT_EQ(summary["scenario"], "ucs");

    const Outcome again = run_hfdem(args);
    EXPECT_NE(again.exit_code, 0);
    EXPECT_NE(again.output.find("not empty"), std::string::npos) << again.output;
    EXPECT_EQ(run_hfdem(args + " --overwrite").exit_code, 0);
}

TEST(Cli, PackWritesTheSpecimen) {
    const fs::path dir = scratch("pack");
    write(dir / "case.toml", tiny_ucs);
    const Outcome o =
        run_hfdem("pack " + (dir / "case.toml").string() + " --out " + (dir / "out").string());
    ASSERT_EQ(o.exit_code, 0) << o.output;
    EXPECT_TRUE(fs::exists(dir / "out" / "particles.csv"));
    EXPECT_NE(o.output.find("porosity"), std::string::npos);
}
