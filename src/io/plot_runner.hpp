#pragma once

// The figures of a run (docs/figures.md): runs python/hfdem_plot.py, which reads the
// run's output files and writes the figures (PNG, PDF, SVG) into RUN_DIR/figures/.

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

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

// The file formats a figure can be written in (the script's FORMATS, which checks them
// again when run by hand), and the default.
inline constexpr const char* plot_formats[] = {"png", "pdf", "svg"};
inline constexpr const char* default_plot_format = "png";

struct PlotOptions {
    bool quiet = false; // only errors are printed
    std::vector<std::string> formats{default_plot_format};
    bool titles = true; // false: figures without titles (for a paper's own captions)
};

// The formats of a comma-separated list ("pdf,png"), each once, in the list's order.
// Throws PlotError naming the value that is not one of plot_formats, and those.
std::vector<std::string> parse_plot_formats(const std::string& list);

// $HFDEM_PYTHON when set and not empty, else /usr/bin/python3 (Debian's, which
// scripts/install-dependencies.sh equips with numpy and matplotlib). A name without a
// slash is looked up on PATH.
std::filesystem::path plot_interpreter();

// hfdem_plot.py next to the running executable (the build copies it there), else in the
// source tree the program was built from. Throws PlotError naming both places.
std::filesystem::path find_plot_script();

// Runs the script on `run_dir` with `options` and waits for it. Throws PlotError when it
// cannot start or does not exit 0.
void make_figures(const std::filesystem::path& run_dir, const PlotOptions& options);

} // namespace hfdem
