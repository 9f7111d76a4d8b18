#pragma once

// `hfdem cases --slurm-array DIR/job.sh`: the batch as a Slurm job array (docs/long-runs.md,
// "Batches on a cluster"). One array task per case, longest expected first
// (case_order.hpp); task i runs `hfdem cases --only CASE_i` with the batch's --out and
// --cases-dir, so it is the serial batch of one case: a requeued or resubmitted task
// skips a finished case and resumes an interrupted one from its checkpoint. Each task
// then rebuilds the table over the cases in OUT (`hfdem cases --table-only`, one task at
// a time under a lock), so the last task to finish leaves the whole table.

#include "scenarios/case_batch.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace hfdem {

struct SlurmArrayRequest {
    std::filesystem::path script;    // the job script to write, e.g. DIR/job.sh
    std::filesystem::path program;   // the hfdem binary the tasks run
    std::filesystem::path out_dir;   // the batch's --out
    std::filesystem::path cases_dir; // the batch's --cases-dir
    std::vector<BatchCase> cases;    // the selected cases (the order is the script's)
    // #SBATCH --cpus-per-task, and the tasks' --threads where SLURM_CPUS_PER_TASK is unset.
    int threads = 1;
    bool quiet = false;     // --quiet for the tasks
    bool ascii_vtk = false; // --ascii-vtk for the tasks
};

// The folder of the tasks' Slurm logs: OUT/slurm (Slurm does not create it).
std::filesystem::path slurm_log_directory(const std::filesystem::path& out_dir);

// The job script's text; its paths absolute, every word quoted for the shell.
std::string slurm_array_script(const SlurmArrayRequest& request);

// Writes the script (atomically, executable) and creates the log folder. The cases in
// the order the array runs them.
std::vector<BatchCase> write_slurm_array_script(const SlurmArrayRequest& request);

} // namespace hfdem
