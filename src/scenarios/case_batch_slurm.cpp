#include "scenarios/case_batch_slurm.hpp"

#include "io/atomic_file.hpp"
#include "io/shell_quote.hpp"
#include "scenarios/case_order.hpp"

#include <fmt/format.h>

namespace hfdem {

namespace fs = std::filesystem;

namespace {

// Absolute: a task may start in another folder than the command that wrote it.
std::string plain_path(const fs::path& path) {
    return fs::absolute(path).lexically_normal().string();
}

// For the script's commands.
std::string quoted_path(const fs::path& path) {
    return shell_quoted(plain_path(path));
}

} // namespace

fs::path slurm_log_directory(const fs::path& out_dir) {
    return out_dir / "slurm";
}

std::string slurm_array_script(const SlurmArrayRequest& r) {
    const std::string program = quoted_path(r.program);
    const std::string out = quoted_path(r.out_dir);
    std::string names;
    for (const BatchCase& c : r.cases)
        names += "    " + shell_quoted(c.name) + "\n";
    const std::string lock = quoted_path(r.out_dir / ".comparison.lock");
    const std::string task_flags =
        std::string(r.quiet ? " --quiet" : "") + (r.ascii_vtk ? " --ascii-vtk" : "");
    return fmt::format(
        R"(#!/bin/bash
# A Slurm job array of hfdem cases, written by `hfdem cases --slurm-array`
# (docs/long-runs.md, "Batches on a cluster"): one array task per case, {count} in all,
# the longest expected first.
#
# Submit it with
#     sbatch {script}
# (options on the command line win over the #SBATCH lines below, e.g.
#     sbatch --cpus-per-task=16 --time=24:00:00 --partition=NAME {script}).
# Task i runs `hfdem cases --only CASE_i` into OUT/CASE_i/ with SLURM_CPUS_PER_TASK
# threads: a requeued or resubmitted task skips a finished case and resumes an
# interrupted one from its checkpoint (resubmit the whole script after a failure; the
# finished cases cost nothing). Then it rebuilds OUT/comparison.md and comparison.csv
# over the cases there, so the last task to finish leaves the whole table (again at any
# time: hfdem cases --table-only --out OUT). The tasks' logs are in OUT/slurm/, each
# case's own run.log and batch.json in its folder.
#     OUT = {out_plain}
#SBATCH --job-name=hfdem-cases
#SBATCH --array=0-{last}
#SBATCH --cpus-per-task={threads}
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output={log_pattern}
set -uo pipefail

cases=(
{names})
task=${{SLURM_ARRAY_TASK_ID:?not set: submit this script with sbatch (or set it to 0-{last})}}
if ! [[ $task =~ ^[0-9]+$ ]] || ((task >= ${{#cases[@]}})); then
    echo "hfdem job array: SLURM_ARRAY_TASK_ID=$task: expected 0 to {last}" >&2
    exit 2
fi
name=${{cases[$task]}}

{program} cases --out {out} --cases-dir {cases_dir} --only "$name" \
    --threads "${{SLURM_CPUS_PER_TASK:-{threads}}}"{task_flags}
status=$?
# One task at a time rebuilds the table, each after its own case's files are written.
if command -v flock >/dev/null; then
    flock {lock} {program} cases --table-only --quiet --out {out} >/dev/null
else
    {program} cases --table-only --quiet --out {out} >/dev/null
fi
exit $status
)",
        fmt::arg("count", r.cases.size()), fmt::arg("script", quoted_path(r.script)),
        fmt::arg("out", out), fmt::arg("out_plain", plain_path(r.out_dir)),
        fmt::arg("last", r.cases.size() - 1), fmt::arg("threads", r.threads),
        fmt::arg("log_pattern", plain_path(slurm_log_directory(r.out_dir) / "%x-%A_%a.log")),
        fmt::arg("names", names), fmt::arg("program", program),
        fmt::arg("cases_dir", quoted_path(r.cases_dir)), fmt::arg("task_flags", task_flags),
        fmt::arg("lock", lock));
}

std::vector<BatchCase> write_slurm_array_script(const SlurmArrayRequest& request) {
    SlurmArrayRequest ordered = request;
    ordered.cases = longest_expected_first(request.cases);
    fs::create_directories(slurm_log_directory(request.out_dir));
    if (request.script.has_parent_path())
        fs::create_directories(request.script.parent_path());
    write_file_atomically(request.script, slurm_array_script(ordered));
    fs::permissions(request.script,
                    fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                    fs::perm_options::add);
    return ordered.cases;
}

} // namespace hfdem
