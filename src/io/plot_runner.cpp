#include "io/plot_runner.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <iterator>
#include <spawn.h>
#include <string>
#include <sys/wait.h>
#include <vector>

extern char** environ;

namespace hfdem {

namespace {

// hfdem_plot.py's exit code when numpy or matplotlib cannot be imported.
constexpr int script_exit_missing_module = 3;

std::string install_hint() {
    return std::string("scripts/install-dependencies.sh installs python3, python3-numpy and "
                       "python3-matplotlib for ") +
           default_plot_interpreter + " (or set " + plot_interpreter_variable +
           " to an interpreter that has numpy and matplotlib)";
}

std::string joined(const std::vector<std::string>& items, const char* separator) {
    std::string out;
    for (const std::string& item : items)
        out += (out.empty() ? "" : separator) + item;
    return out;
}

} // namespace

std::vector<std::string> parse_plot_formats(const std::string& list) {
    std::vector<std::string> formats;
    std::size_t begin = 0;
    while (begin <= list.size()) {
        const std::size_t end = std::min(list.find(',', begin), list.size());
        const std::string format = list.substr(begin, end - begin);
        const std::vector<std::string> allowed(std::begin(plot_formats), std::end(plot_formats));
        if (std::find(allowed.begin(), allowed.end(), format) == allowed.end())
            throw PlotError("'" + format + "' is not a figure format; allowed: " +
                            joined(allowed, ", ") + " (a comma-separated list, e.g. pdf,png)");
        if (std::find(formats.begin(), formats.end(), format) == formats.end())
            formats.push_back(format);
        begin = end + 1;
    }
    return formats;
}

std::filesystem::path plot_interpreter() {
    const char* value = std::getenv(plot_interpreter_variable);
    if (value != nullptr && value[0] != '\0')
        return value;
    return default_plot_interpreter;
}

std::filesystem::path find_plot_script() {
    namespace fs = std::filesystem;
    std::vector<fs::path> candidates;
    std::error_code error;
    const fs::path executable = fs::read_symlink("/proc/self/exe", error);
    if (!error)
        candidates.push_back(executable.parent_path() / plot_script_name);
#ifdef HFDEM_PLOT_SCRIPT_SOURCE
    candidates.emplace_back(HFDEM_PLOT_SCRIPT_SOURCE);
#endif
    std::string tried;
    for (const fs::path& candidate : candidates) {
        if (fs::is_regular_file(candidate, error))
            return candidate;
        tried += (tried.empty() ? "" : ", ") + candidate.string();
    }
    throw PlotError(std::string("the plotting script ") + plot_script_name +
                    " is not next to the hfdem program nor in its source tree (looked at: " +
                    (tried.empty() ? std::string("nowhere") : tried) +
                    "); rebuild hfdem, which copies it next to the program");
}

void make_figures(const std::filesystem::path& run_dir, const PlotOptions& options) {
    const std::filesystem::path interpreter = plot_interpreter();
    const std::filesystem::path script = find_plot_script();
    std::vector<std::string> arguments{interpreter.string(), script.string(), run_dir.string(),
                                       "--format", joined(options.formats, ",")};
    if (options.quiet)
        arguments.emplace_back("--quiet");
    if (!options.titles)
        arguments.emplace_back("--no-titles");
    std::vector<char*> argv;
    for (std::string& a : arguments)
        argv.push_back(a.data());
    argv.push_back(nullptr);

    // The child writes to the same stderr: ours must be out first.
    std::cout.flush();
    std::cerr.flush();
    std::fflush(nullptr);
    pid_t child = 0;
    // posix_spawnp: a name without a slash is looked up on PATH, a path is used as is.
    const int spawn_error = ::posix_spawnp(&child, argv[0], nullptr, nullptr, argv.data(), environ);
    if (spawn_error != 0)
        throw PlotError("cannot run the Python interpreter " + interpreter.string() + " (" +
                        plot_interpreter_variable + ", default " + default_plot_interpreter +
                        "): " + std::strerror(spawn_error) + "; " + install_hint());
    int status = 0;
    while (::waitpid(child, &status, 0) < 0)
        if (errno != EINTR)
            throw PlotError(std::string("waiting for the plotting script failed: ") +
                            std::strerror(errno));
    if (WIFSIGNALED(status))
        throw PlotError(std::string(plot_script_name) + " was ended by signal " +
                        std::to_string(WTERMSIG(status)));
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 1;
    if (code == script_exit_missing_module)
        throw PlotError("numpy or matplotlib is missing for " + interpreter.string() + "; " +
                        install_hint());
    if (code != 0)
        throw PlotError(std::string(plot_script_name) + " failed (exit code " +
                        std::to_string(code) + ") on " + run_dir.string() +
                        "; its messages are above");
}

} // namespace hfdem
