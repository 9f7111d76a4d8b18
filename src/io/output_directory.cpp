#include "io/output_directory.hpp"

#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"
#include "io/plot_runner.hpp"

#include <stdexcept>

namespace hfdem {

void prepare_output_directory(const std::filesystem::path& dir, OutputMode mode) {
    namespace fs = std::filesystem;
    const fs::path checkpoint = dir / checkpoint_file_name;
    if (mode == OutputMode::resume) {
        if (!fs::is_directory(dir))
            throw CheckpointError("cannot resume: the output directory " + dir.string() +
                                  " does not exist (run without --resume to start the run)");
        if (!fs::exists(checkpoint))
            throw CheckpointError("cannot resume: " + dir.string() + " holds no " +
                                  std::string(checkpoint_file_name) +
                                  " (nothing to resume; run without --resume to start afresh)");
        return;
    }
    if (fs::exists(dir)) {
        if (!fs::is_directory(dir))
            throw std::runtime_error("output path " + dir.string() +
                                     " exists and is not a directory");
        if (mode == OutputMode::fresh && !fs::is_empty(dir))
            throw std::runtime_error("output directory " + dir.string() +
                                     " is not empty; choose another, pass --overwrite to replace "
                                     "its results, or --resume to continue the run it holds");
        // A checkpoint left by an earlier run is not this run's: never resume from it.
        fs::remove(checkpoint);
        // Nor are its figures (a run with --no-plots would leave them looking current).
        fs::remove_all(dir / plot_directory_name);
        return;
    }
    fs::create_directories(dir);
}

} // namespace hfdem
