#pragma once

#include <filesystem>

namespace hfdem {

enum class OutputMode {
    fresh,     // a new or empty directory only: a finished run is never clobbered by accident
    overwrite, // any directory; a previous run's checkpoint is removed (it is not this run's)
    resume,    // the directory of an earlier run of the case, holding its checkpoint
};

// The mode of the --resume and --overwrite flags (resume wins; neither: fresh).
inline OutputMode output_mode(bool resume, bool overwrite) {
    return resume ? OutputMode::resume : overwrite ? OutputMode::overwrite : OutputMode::fresh;
}

// Readies `dir` for a run. fresh: creates it if needed, refuses (std::runtime_error)
// a non-empty one. overwrite: creates it if needed, removes DIR/checkpoint.bin and the
// figures directory DIR/figures/.
// resume: `dir` must hold checkpoint.bin, else CheckpointError (io/checkpoint.hpp).
void prepare_output_directory(const std::filesystem::path& dir, OutputMode mode);

} // namespace hfdem
