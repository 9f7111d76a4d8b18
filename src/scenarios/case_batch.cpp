#include "scenarios/case_batch.hpp"

#include "core/wall_clock.hpp"
#include "io/atomic_file.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fcntl.h>
#include <fmt/format.h>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <signal.h>
#include <sstream>
#include <sys/types.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace hfdem {

namespace fs = std::filesystem;

namespace {

// `hfdem run` exits 4 when it refuses a checkpoint (apps/hfdem.cpp); the batch then
// starts the case afresh.
constexpr int exit_checkpoint_refused = 4;
// A child that could not be executed at all.
constexpr int exit_exec_failed = 127;
// How long the batch sleeps between looks at its children.
constexpr auto poll_interval = std::chrono::milliseconds(100);
// The longest failure message kept in batch.json and the table.
constexpr std::size_t max_message_length = 300;

std::optional<nlohmann::json> read_json(const fs::path& path) {
    std::ifstream in(path);
    if (!in)
        return std::nullopt;
    try {
        nlohmann::json value = nlohmann::json::parse(in);
        if (!value.is_object())
            return std::nullopt;
        return value;
    } catch (const nlohmann::json::exception&) {
        return std::nullopt; // half-written by hand or truncated: not a report
    }
}

bool summary_complete(const nlohmann::json& summary) {
    const auto reason = summary.find("stop_reason");
    if (reason == summary.end() || !reason->is_string())
        return false;
    const auto interrupted = summary.find("interrupted");
    return interrupted == summary.end() || !interrupted->is_boolean() || !interrupted->get<bool>();
}

template <class T> std::optional<T> number(const nlohmann::json& object, const char* key) {
    const auto it = object.find(key);
    if (it == object.end() || !it->is_number())
        return std::nullopt;
    return it->get<T>();
}

bool interrupted_exit(int exit_code) {
    return exit_code == 128 + SIGINT || exit_code == 128 + SIGTERM;
}

std::string last_message(const fs::path& log) {
    std::ifstream in(log);
    std::string line, last, last_hfdem;
    while (std::getline(in, line)) {
        if (line.find_first_not_of(" \t\r") == std::string::npos)
            continue;
        last = line;
        if (line.rfind("hfdem:", 0) == 0)
            last_hfdem = line;
    }
    std::string message = last_hfdem.empty() ? last : last_hfdem;
    if (message.size() > max_message_length)
        message = message.substr(0, max_message_length) + "...";
    return message;
}

std::string cell(const std::optional<double>& value, int decimals) {
    return value ? fmt::format("{:.{}f}", *value, decimals) : "-";
}
std::string cell(const std::optional<long long>& value) {
    return value ? fmt::format("{}", *value) : "-";
}
std::string csv_value(const std::optional<double>& value) {
    return value ? fmt::format("{}", *value) : "";
}
std::string csv_value(const std::optional<long long>& value) {
    return value ? fmt::format("{}", *value) : "";
}
std::string cell(const std::optional<bool>& value) {
    return value ? (*value ? "yes" : "no") : "-";
}
std::string csv_value(const std::optional<bool>& value) {
    return value ? (*value ? "true" : "false") : "";
}
std::string csv_text(const std::string& text) {
    if (text.find_first_of(",\"\n") == std::string::npos)
        return text;
    std::string quoted = "\"";
    for (char c : text) {
        if (c == '"')
            quoted += '"';
        quoted += c == '\n' ? ' ' : c;
    }
    return quoted + "\"";
}
std::string markdown_text(const std::string& text) {
    std::string out;
    for (char c : text) {
        if (c == '|')
            out += "\\|";
        else
            out += c == '\n' ? ' ' : c;
    }
    return out;
}

std::string status_text(const CaseRow& row) {
    std::string text = case_status_name(row.status);
    if (!row.failure.empty())
        text += ": " + row.failure;
    return text;
}

// The child process: its own process group (a Ctrl-C at the terminal reaches the batch
// only, which passes it on once), stdout discarded, stderr into the log.
pid_t launch(const fs::path& program, const std::vector<std::string>& arguments,
             const fs::path& log) {
    std::vector<std::string> words;
    words.push_back(program.string());
    words.insert(words.end(), arguments.begin(), arguments.end());
    std::vector<char*> argv;
    for (std::string& w : words)
        argv.push_back(w.data());
    argv.push_back(nullptr);
    const int log_fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (log_fd < 0)
        throw std::runtime_error("cannot write " + log.string() + ": " + std::strerror(errno));
    const int null_fd = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::setpgid(0, 0);
        if (null_fd >= 0)
            ::dup2(null_fd, STDOUT_FILENO);
        ::dup2(log_fd, STDERR_FILENO);
        ::execv(argv[0], argv.data());
        const char message[] = "hfdem: cases: cannot execute the hfdem program\n";
        [[maybe_unused]] const auto written = ::write(STDERR_FILENO, message, sizeof message - 1);
        ::_exit(exit_exec_failed);
    }
    ::close(log_fd);
    if (null_fd >= 0)
        ::close(null_fd);
    if (pid < 0)
        throw std::runtime_error(std::string("cannot start a child process: ") +
                                 std::strerror(errno));
    return pid;
}

struct Running {
    pid_t pid = 0;
    std::size_t index = 0; // into the batch's case list
    std::chrono::steady_clock::time_point start;
    bool resumed = false;
};

} // namespace

const char* case_status_name(CaseStatus status) {
    switch (status) {
    case CaseStatus::finished:
        return "finished";
    case CaseStatus::failed:
        return "failed";
    case CaseStatus::interrupted:
        return "interrupted";
    case CaseStatus::not_run:
        return "not run";
    }
    return "?";
}

std::vector<BatchCase> list_cases(const fs::path& cases_dir) {
    if (!fs::is_directory(cases_dir))
        throw BatchError("the cases folder " + cases_dir.string() + " does not exist");
    std::vector<BatchCase> cases;
    for (const fs::directory_entry& entry : fs::directory_iterator(cases_dir))
        if (entry.is_regular_file() && entry.path().extension() == ".toml")
            cases.push_back({entry.path().stem().string(), entry.path()});
    std::sort(cases.begin(), cases.end(),
              [](const BatchCase& a, const BatchCase& b) { return a.name < b.name; });
    if (cases.empty())
        throw BatchError("the cases folder " + cases_dir.string() + " holds no case (*.toml)");
    return cases;
}

std::vector<std::string> split_case_names(const std::string& list) {
    std::vector<std::string> names;
    std::stringstream s(list);
    std::string name;
    while (std::getline(s, name, ',')) {
        const auto first = name.find_first_not_of(" \t");
        if (first == std::string::npos)
            continue;
        const auto last = name.find_last_not_of(" \t");
        names.push_back(name.substr(first, last - first + 1));
    }
    return names;
}

std::vector<BatchCase> select_cases(const std::vector<BatchCase>& available,
                                    const std::vector<std::string>& only) {
    if (only.empty())
        return available;
    std::vector<std::string> unknown;
    for (const std::string& name : only)
        if (std::none_of(available.begin(), available.end(),
                         [&](const BatchCase& c) { return c.name == name; }))
            unknown.push_back(name);
    if (!unknown.empty()) {
        std::string names;
        for (const BatchCase& c : available)
            names += (names.empty() ? "" : ", ") + c.name;
        std::string wrong;
        for (const std::string& n : unknown)
            wrong += (wrong.empty() ? "'" : ", '") + n + "'";
        throw BatchError(
            fmt::format("no case named {}; the available cases are: {}", wrong, names));
    }
    std::vector<BatchCase> chosen;
    for (const BatchCase& c : available)
        if (std::find(only.begin(), only.end(), c.name) != only.end())
            chosen.push_back(c);
    return chosen;
}

bool case_finished(const fs::path& case_dir) {
    const auto summary = read_json(case_dir / "summary.json");
    return summary && summary_complete(*summary);
}

CaseRow read_case_row(const fs::path& case_dir, const std::string& name) {
    CaseRow row;
    row.name = name;
    const auto summary = read_json(case_dir / "summary.json");
    const auto record = read_json(case_dir / batch_record_file_name);
    if (summary && summary_complete(*summary)) {
        row.status = CaseStatus::finished;
    } else if (record) {
        const int exit_code = number<int>(*record, "exit_code").value_or(-1);
        const std::string error = record->value("error", std::string());
        row.status = interrupted_exit(exit_code) ? CaseStatus::interrupted : CaseStatus::failed;
        row.failure = exit_code == 0
                          ? "exit 0 without a complete summary.json"
                          : fmt::format("exit {}{}{}", exit_code, error.empty() ? "" : ": ", error);
    } else if (summary) {
        row.status = CaseStatus::interrupted;
        row.failure = "partial report";
    }
    if (!summary)
        return row;
    const nlohmann::json& s = *summary;
    row.particles = number<long long>(s, "particles");
    row.initiation_pressure_mpa = number<double>(s, "crack_initiation_pressure_mpa");
    row.breakdown_pressure_mpa = number<double>(s, "breakdown_pressure_mpa");
    if (const auto it = s.find("breakdown_confirmed"); it != s.end() && it->is_boolean())
        row.breakdown_confirmed = it->get<bool>();
    row.cracks_tensile = number<long long>(s, "cracks_tensile");
    row.cracks_shear = number<long long>(s, "cracks_shear");
    row.tensile_percent = number<double>(s, "tensile_percent");
    row.total_crack_length_mm = number<double>(s, "total_crack_length_mm");
    row.fracture_azimuth_deg = number<double>(s, "fracture_azimuth_deg");
    row.fluid_at_boundary_time_since_injection_s =
        number<double>(s, "fluid_at_boundary_time_since_injection_s");
    row.mean_crack_aperture_at_boundary_mm =
        number<double>(s, "mean_crack_aperture_at_boundary_mm");
    row.wall_time_s = number<double>(s, "wall_time_s");
    row.stop_reason = s.value("stop_reason", std::string());
    if (const auto it = s.find("inputs"); it != s.end() && it->is_object())
        for (const auto& [key, value] : it->items())
            row.inputs.emplace_back(key,
                                    value.is_string() ? value.get<std::string>() : value.dump());
    return row;
}

std::vector<std::string> cases_in_output(const fs::path& out_dir) {
    std::vector<std::string> names;
    if (!fs::is_directory(out_dir))
        return names;
    for (const fs::directory_entry& entry : fs::directory_iterator(out_dir))
        if (entry.is_directory() && (fs::exists(entry.path() / "summary.json") ||
                                     fs::exists(entry.path() / batch_record_file_name)))
            names.push_back(entry.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

std::string comparison_markdown(const std::vector<CaseRow>& rows) {
    std::string out =
        "# Comparison of the cases\n\n"
        "Written by `hfdem cases` from each case's summary.json (docs/hydrofrac.md): the "
        "borehole pressure at the first crack after injection started (initiation) and its "
        "peak (breakdown) and whether the pressure fell clearly below it afterwards "
        "(confirmed; 'no': a censored maximum), the crack counts over the whole catalogue, "
        "the sum of the crack widths (length), the fracture azimuth from +x, the time from "
        "the start of injection to the fluid at the boundary and the mean crack aperture "
        "then (the source's measurement point), the run's wall time and why it stopped. "
        "'-': no value (no crack, the fluid never at the boundary, or no report).\n\n"
        "| case | status | particles | initiation (MPa) | breakdown (MPa) | confirmed | "
        "tensile | shear | tensile (%) | crack length (mm) | azimuth (deg) | fluid at "
        "boundary (ms) | aperture there (um) | wall time (s) | stop reason |\n"
        "|---|---|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
    const auto times_1000 = [](const std::optional<double>& v) {
        return v ? std::optional(1000.0 * *v) : std::nullopt;
    };
    for (const CaseRow& r : rows)
        out += fmt::format(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            markdown_text(r.name), markdown_text(status_text(r)), cell(r.particles),
            cell(r.initiation_pressure_mpa, 2), cell(r.breakdown_pressure_mpa, 2),
            cell(r.breakdown_confirmed), cell(r.cracks_tensile), cell(r.cracks_shear),
            cell(r.tensile_percent, 1), cell(r.total_crack_length_mm, 1),
            cell(r.fracture_azimuth_deg, 1),
            cell(times_1000(r.fluid_at_boundary_time_since_injection_s), 2),
            cell(times_1000(r.mean_crack_aperture_at_boundary_mm), 2), cell(r.wall_time_s, 1),
            r.stop_reason.empty() ? "-" : markdown_text(r.stop_reason));
    return out;
}

namespace {

// The input keys whose values differ between the rows that have inputs (a key that
// some of them lack counts as differing), in the order they first appear.
std::vector<std::string> varied_inputs(const std::vector<CaseRow>& rows) {
    std::vector<std::string> keys;
    std::map<std::string, std::set<std::string>> values;
    std::map<std::string, std::size_t> holders;
    std::size_t with_inputs = 0;
    for (const CaseRow& r : rows) {
        if (r.inputs.empty())
            continue;
        ++with_inputs;
        for (const auto& [key, value] : r.inputs) {
            if (!values.count(key))
                keys.push_back(key);
            values[key].insert(value);
            ++holders[key];
        }
    }
    std::vector<std::string> varied;
    for (const std::string& key : keys)
        if (values[key].size() > 1 || holders[key] < with_inputs)
            varied.push_back(key);
    return varied;
}

std::string input_value(const CaseRow& row, const std::string& key) {
    for (const auto& [k, v] : row.inputs)
        if (k == key)
            return v;
    return {};
}

} // namespace

std::string comparison_csv(const std::vector<CaseRow>& rows) {
    // The inputs that differ between the cases first, after the name (none when the
    // summaries hold no inputs or all agree).
    const std::vector<std::string> varied = varied_inputs(rows);
    std::string out = "case,";
    for (const std::string& key : varied)
        out += csv_text(key) + ",";
    out += "status,particles,initiation_pressure_mpa,breakdown_pressure_mpa,"
           "breakdown_confirmed,cracks_tensile,cracks_shear,tensile_percent,"
           "total_crack_length_mm,fracture_azimuth_deg,"
           "fluid_at_boundary_time_since_injection_s,"
           "mean_crack_aperture_at_boundary_mm,wall_time_s,stop_reason,failure\n";
    for (const CaseRow& r : rows) {
        out += csv_text(r.name) + ",";
        for (const std::string& key : varied)
            out += csv_text(input_value(r, key)) + ",";
        out += fmt::format(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", case_status_name(r.status),
            csv_value(r.particles), csv_value(r.initiation_pressure_mpa),
            csv_value(r.breakdown_pressure_mpa), csv_value(r.breakdown_confirmed),
            csv_value(r.cracks_tensile), csv_value(r.cracks_shear), csv_value(r.tensile_percent),
            csv_value(r.total_crack_length_mm), csv_value(r.fracture_azimuth_deg),
            csv_value(r.fluid_at_boundary_time_since_injection_s),
            csv_value(r.mean_crack_aperture_at_boundary_mm), csv_value(r.wall_time_s),
            csv_text(r.stop_reason), csv_text(r.failure));
    }
    return out;
}

std::vector<CaseRow> write_comparison(const fs::path& out_dir,
                                      const std::vector<BatchCase>& cases) {
    std::vector<CaseRow> rows;
    for (const BatchCase& c : cases)
        rows.push_back(read_case_row(out_dir / c.name, c.name));
    fs::create_directories(out_dir);
    write_file_atomically(out_dir / "comparison.md", comparison_markdown(rows));
    write_file_atomically(out_dir / "comparison.csv", comparison_csv(rows));
    return rows;
}

BatchOutcome run_case_batch(const std::vector<BatchCase>& cases, const BatchOptions& options) {
    BatchOutcome outcome;
    std::vector<std::size_t> queue;
    for (std::size_t k = 0; k < cases.size(); ++k) {
        if (case_finished(options.out_dir / cases[k].name)) {
            ++outcome.skipped;
            if (!options.quiet)
                std::cerr << fmt::format("{} {}: finished before, skipped\n", options.progress_tag,
                                         cases[k].name);
        } else {
            queue.push_back(k);
        }
    }
    const int total = static_cast<int>(queue.size());

    auto start = [&](std::size_t index, bool resume) {
        const BatchCase& c = cases[index];
        const fs::path dir = options.out_dir / c.name;
        fs::create_directories(dir);
        // A stale record or partial report must not describe this run.
        fs::remove(dir / batch_record_file_name);
        if (!resume)
            fs::remove(dir / "summary.json");
        std::vector<std::string> arguments = {"run",
                                              c.case_file.string(),
                                              "--out",
                                              dir.string(),
                                              "--threads",
                                              std::to_string(options.threads),
                                              resume ? "--resume" : "--overwrite"};
        if (options.quiet)
            arguments.push_back("--quiet");
        if (options.ascii_vtk)
            arguments.push_back("--ascii-vtk");
        Running r;
        r.pid = launch(options.program, arguments, dir / batch_log_file_name);
        r.index = index;
        r.start = std::chrono::steady_clock::now();
        r.resumed = resume;
        ++outcome.started;
        // The count only where there is more than one case to count (an MPI rank runs
        // its cases one batch of one at a time).
        const std::string count =
            total > 1 ? fmt::format(" ({}/{})", outcome.started, total) : std::string();
        if (!options.quiet)
            std::cerr << fmt::format("{} {}: started{}{}, log in {}\n", options.progress_tag,
                                     c.name, resume ? " (resuming its checkpoint)" : "", count,
                                     (dir / batch_log_file_name).string());
        return r;
    };

    std::vector<Running> running;
    std::size_t next = 0;
    while (next < queue.size() || !running.empty()) {
        const int signal = options.stop_signal ? options.stop_signal() : 0;
        if (signal != 0 && outcome.stop_signal == 0) {
            outcome.stop_signal = signal;
            next = queue.size(); // start nothing more
            for (const Running& r : running)
                ::kill(r.pid, signal);
        }
        while (outcome.stop_signal == 0 && next < queue.size() &&
               static_cast<int>(running.size()) < std::max(1, options.jobs)) {
            const std::size_t index = queue[next++];
            const bool resume = fs::exists(options.out_dir / cases[index].name / "checkpoint.bin");
            running.push_back(start(index, resume));
        }
        int status = 0;
        const pid_t pid = ::waitpid(-1, &status, WNOHANG);
        if (pid == 0 || (pid < 0 && errno == EINTR)) {
            std::this_thread::sleep_for(poll_interval);
            continue;
        }
        if (pid < 0)
            throw std::runtime_error(std::string("waiting for the cases: ") + std::strerror(errno));
        const auto it = std::find_if(running.begin(), running.end(),
                                     [&](const Running& r) { return r.pid == pid; });
        if (it == running.end())
            continue; // not one of ours
        const Running done = *it;
        running.erase(it);
        const BatchCase& c = cases[done.index];
        const fs::path dir = options.out_dir / c.name;
        const int exit_code = WIFEXITED(status)     ? WEXITSTATUS(status)
                              : WIFSIGNALED(status) ? 128 + WTERMSIG(status)
                                                    : -1;
        if (exit_code == exit_checkpoint_refused && done.resumed && outcome.stop_signal == 0) {
            if (!options.quiet)
                std::cerr << fmt::format("{} {}: its checkpoint was refused ({}); "
                                         "starting it afresh\n",
                                         options.progress_tag, c.name,
                                         last_message(dir / batch_log_file_name));
            --outcome.started;
            running.push_back(start(done.index, false));
            continue;
        }
        const double seconds = seconds_since(done.start);
        const std::string error = exit_code == 0 ? "" : last_message(dir / batch_log_file_name);
        nlohmann::ordered_json record;
        record["case"] = c.name;
        record["case_file"] = c.case_file.string();
        record["exit_code"] = exit_code;
        record["error"] = error;
        record["wall_time_s"] = seconds;
        record["threads"] = options.threads;
        write_file_atomically(dir / batch_record_file_name, record.dump(2) + "\n");
        const CaseRow row = read_case_row(dir, c.name);
        if (row.status == CaseStatus::failed)
            ++outcome.failed;
        if (!options.quiet)
            std::cerr << fmt::format("{} {}: {} after {:.1f} s{}\n", options.progress_tag, c.name,
                                     status_text(row), seconds,
                                     row.stop_reason.empty() ? "" : " (" + row.stop_reason + ")");
    }
    return outcome;
}

} // namespace hfdem
