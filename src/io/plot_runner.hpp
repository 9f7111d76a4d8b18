#pragma once

// The figures of a run (docs/figures.md): runs python/hfdem_plot.py, which reads the
// run's output files and writes PNG files into RUN_DIR/figures/.

#include <filesystem>
#include <stdexcept>

namespace hfdem {

// The figures could not be made: no interpreter, no script, or the script failed (its
// own messages are on stderr already).
class PlotError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

inline constexpr const char* plot_directory_name = "figures";
inline constexpr const char* plot_script_name = "hfdem_plot.py";
inline constexpr const char* plot_interpreter_variable = "HFDEM_PYTHON";
inline constexpr const char* default_plot_interpreter = "/usr/bin/python3";

// $HFDEM_PYTHON when set and not empty, else /usr/bin/python3 (Debian's, which
// scripts/install-dependencies.sh equips with numpy and matplotlib). A name without a
// slash is looked up on PATH.
std::filesystem::path plot_interpreter();

// hfdem_plot.py next to the running executable (the build copies it there), else in the
// source tree the program was built from. Throws PlotError naming both places.
std::filesystem::path find_plot_script();

// Runs the script on `run_dir` (with --quiet when `quiet`: then only errors are
// printed) and waits for it. Throws PlotError when it cannot start or does not exit 0.
void make_figures(const std::filesystem::path& run_dir, bool quiet);

} // namespace hfdem
