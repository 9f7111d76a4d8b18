#pragma once

// A case run into its output directory, as `hfdem run` does it (and the Python API's
// hfdem.run): the directory prepared (fresh, overwritten or resumed), SIGINT / SIGTERM
// taken as a request to stop with a checkpoint and a partial report, the scenario run
// and its result written. One function for both, so that they give the same files.

#include "io/case_config.hpp"
#include "io/output_directory.hpp"
#include "scenarios/scenario_result.hpp"

#include <filesystem>
#include <functional>
#include <string>

namespace hfdem {

struct CaseRunRequest {
    std::filesystem::path out_dir;
    int threads = 1;
    bool quiet = false;
    OutputMode mode = OutputMode::fresh;            // resume: continue from out_dir's checkpoint
    VtkEncoding vtk_encoding = VtkEncoding::binary; // RunOptions::vtk_encoding
    std::string case_label;                         // summary.json's case_file (the path as given)
    std::function<void(const ProgressStatus&)> progress; // RunOptions::progress
};

// The result written to out_dir; result.stop_signal != 0 when a signal stopped it (the
// checkpoint and the partial report are then written). Throws InputError before
// anything is written when the case cannot be built, CheckpointError when a resume is
// refused, SimulationError when the run fails.
ScenarioResult run_case_into_directory(const CaseConfig& config, const CaseRunRequest& request);

} // namespace hfdem
