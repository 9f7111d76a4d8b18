// `hfdem cases --slurm-array DIR/job.sh` (scenarios/case_batch_slurm.hpp): the script
// for two tiny cases passes `bash -n`, holds one array task per case (the viscous one
// first) and the requeue; task 1, run by hand as Slurm would (SLURM_ARRAY_TASK_ID set,
// no sbatch), runs its one case through `hfdem cases --only` into OUT/<case>/ with the
// table, and skips it when requeued; a task number past the end is refused.

#include "../support/run_hfdem.hpp"
#include "../support/scratch_directory.hpp"
#include "../support/text_files.hpp"
#include "../support/tiny_cases.hpp"
#include "scenarios/case_batch.hpp"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace fs = std::filesystem;
using hfdem::test::Outcome;
using hfdem::test::read;
using hfdem::test::run_hfdem;
using hfdem::test::tiny_batch_case;
using hfdem::test::write;

namespace {

// The job script's task `task`, as Slurm would start it (no figures: the case's plots
// fail at once, a warning in its run.log).
Outcome run_task(const fs::path& script, const std::string& task) {
    const std::string command = "env -u SLURM_CPUS_PER_TASK SLURM_ARRAY_TASK_ID=" + task +
                                " HFDEM_PYTHON=/bin/false bash " + script.string() + " 2>&1";
    FILE* pipe = popen(command.c_str(), "r");
    std::string output;
    char buffer[4096];
    while (std::fgets(buffer, sizeof buffer, pipe))
        output += buffer;
    const int status = pclose(pipe);
    return {WEXITSTATUS(status), output};
}

} // namespace

TEST(CaseBatchSlurm, TheArrayScriptRunsOneCasePerTaskAndIsRequeueSafe) {
    const fs::path dir = hfdem::test::scratch_directory("case-batch-slurm", "array");
    write(dir / "cases" / "tiny-1.toml",
          tiny_batch_case(1, 24.0, "max_time_s = 0.001\n", "viscosity_pa_s = 1e-4\n"));
    write(dir / "cases" / "tiny-2.toml",
          tiny_batch_case(2, 24.0, "max_time_s = 0.001\n", "viscosity_pa_s = 0.01\n"));
    const fs::path script = dir / "job" / "job.sh", out = dir / "out";
    const Outcome made = run_hfdem("cases --slurm-array " + script.string() + " --out " +
                                   out.string() + " --cases-dir " + (dir / "cases").string());
    ASSERT_EQ(made.exit_code, 0) << made.output;
    EXPECT_NE(made.output.find("submit it with: sbatch"), std::string::npos) << made.output;
    EXPECT_FALSE(fs::exists(out / "tiny-1")); // nothing ran
    EXPECT_TRUE(fs::is_directory(out / "slurm"));
    EXPECT_NE(fs::status(script).permissions() & fs::perms::owner_exec, fs::perms::none);

    const std::string text = read(script);
    for (const char* line : {"#SBATCH --array=0-1\n", "#SBATCH --requeue\n",
                             "#SBATCH --cpus-per-task=1\n", "#SBATCH --open-mode=append\n"})
        EXPECT_NE(text.find(line), std::string::npos) << line << text;
    EXPECT_NE(text.find("#SBATCH --output=" + fs::absolute(out / "slurm").string()),
              std::string::npos)
        << text;
    // The viscous fluid's case first.
    EXPECT_NE(text.find("    'tiny-2'\n    'tiny-1'\n"), std::string::npos) << text;
    EXPECT_NE(text.find("SLURM_CPUS_PER_TASK"), std::string::npos) << text;
    const int syntax = std::system(("bash -n " + script.string()).c_str());
    EXPECT_EQ(syntax, 0) << text;

    // Task 1: the second case, alone, with the table; the first case untouched.
    const Outcome task = run_task(script, "1");
    ASSERT_EQ(task.exit_code, 0) << task.output;
    EXPECT_TRUE(hfdem::case_finished(out / "tiny-1")) << task.output;
    EXPECT_FALSE(fs::exists(out / "tiny-2"));
    const auto record = nlohmann::json::parse(read(out / "tiny-1" / "batch.json"));
    EXPECT_EQ(record["threads"], 1); // no SLURM_CPUS_PER_TASK: the script's --cpus-per-task
    EXPECT_NE(read(out / "comparison.csv").find("\ntiny-1,"), std::string::npos);
    // Requeued: the finished case is skipped, its report kept.
    const std::string summary = read(out / "tiny-1" / "summary.json");
    const Outcome requeued = run_task(script, "1");
    ASSERT_EQ(requeued.exit_code, 0) << requeued.output;
    EXPECT_NE(requeued.output.find("tiny-1: finished before, skipped"), std::string::npos)
        << requeued.output;
    EXPECT_EQ(read(out / "tiny-1" / "summary.json"), summary);

    const Outcome past_the_end = run_task(script, "2");
    EXPECT_EQ(past_the_end.exit_code, 2) << past_the_end.output;
    EXPECT_NE(past_the_end.output.find("expected 0 to 1"), std::string::npos)
        << past_the_end.output;
    // No array of a batch that runs here.
    const Outcome both = run_hfdem("cases --slurm-array " + script.string() + " --jobs 2 --out " +
                                   out.string() + " --cases-dir " + (dir / "cases").string());
    EXPECT_NE(both.exit_code, 0) << both.output;
    EXPECT_NE(both.output.find("--jobs"), std::string::npos) << both.output;
}
