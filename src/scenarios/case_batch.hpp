#pragma once

// A batch of cases (`hfdem cases`): each case file of a folder runs as a child
// `hfdem run` process into OUT/<case>/, a few at a time; cases that already hold a
// complete summary.json are skipped, so an interrupted batch continues where it stopped.
// Then the comparison table of all of them, OUT/comparison.md and OUT/comparison.csv.

#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace hfdem {

// A wrong request to the batch (an unknown case name, a missing folder): the user's
// input, reported as such.
class BatchError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

struct BatchCase {
    std::string name; // the file's stem: "A1-low"
    std::filesystem::path case_file;
};

// The *.toml files of `cases_dir`, sorted by name. BatchError if the folder does not
// exist or holds none.
std::vector<BatchCase> list_cases(const std::filesystem::path& cases_dir);

// The cases named in `only` (all of them when it is empty), in the order of `available`.
// BatchError naming the unknown names and listing the available ones.
std::vector<BatchCase> select_cases(const std::vector<BatchCase>& available,
                                    const std::vector<std::string>& only);

// The names of a comma-separated list ("A1-low,B1-high"); empty items are dropped.
std::vector<std::string> split_case_names(const std::string& list);

// The per-case record the batch writes next to the run's files (OUT/<case>/batch.json):
// how the child process ended.
inline constexpr const char* batch_record_file_name = "batch.json";
// The child's stderr (progress lines, error messages).
inline constexpr const char* batch_log_file_name = "run.log";

enum class CaseStatus {
    finished,    // a complete summary.json
    failed,      // the run ended with an error (batch.json holds the exit code and message)
    interrupted, // stopped by a signal; the summary, if any, is partial
    not_run,     // nothing there yet
};

const char* case_status_name(CaseStatus status);

// One row of the comparison table, read from OUT/<case>/summary.json (and batch.json).
// A value the summary does not hold, or holds as null, is empty.
struct CaseRow {
    std::string name;
    CaseStatus status = CaseStatus::not_run;
    std::string failure; // for failed / interrupted: what happened
    std::optional<long long> particles;
    std::optional<double> initiation_pressure_mpa;
    std::optional<double> breakdown_pressure_mpa;
    std::optional<bool> breakdown_confirmed; // false: a censored maximum
    std::optional<long long> cracks_tensile;
    std::optional<long long> cracks_shear;
    std::optional<double> tensile_percent;
    std::optional<double> total_crack_length_mm;
    std::optional<double> fracture_azimuth_deg;
    // The source's measurement point (null: the fluid never got there).
    std::optional<double> fluid_at_boundary_time_since_injection_s;
    std::optional<double> mean_crack_aperture_at_boundary_mm;
    std::optional<double> wall_time_s;
    std::string stop_reason;
    // The summary's "inputs" (io/case_values.hpp), each value as text, in schema order.
    std::vector<std::pair<std::string, std::string>> inputs;
};

// True when `case_dir` holds a summary.json that parses, carries a stop_reason and is
// not the partial report of an interrupted run.
bool case_finished(const std::filesystem::path& case_dir);

CaseRow read_case_row(const std::filesystem::path& case_dir, const std::string& name);

// The subfolders of `out_dir` that hold a summary.json or a batch.json, sorted: the
// cases a table can be rebuilt from (`hfdem cases --table-only`).
std::vector<std::string> cases_in_output(const std::filesystem::path& out_dir);

std::string comparison_markdown(const std::vector<CaseRow>& rows);
std::string comparison_csv(const std::vector<CaseRow>& rows);

// Reads the rows of `cases` (by name, in their order) from OUT/<name>/ and writes
// OUT/comparison.md and OUT/comparison.csv, each atomically: the table of every batch
// (hfdem cases, hfdem sweep, hfdem.sweep). Returns the rows.
std::vector<CaseRow> write_comparison(const std::filesystem::path& out_dir,
                                      const std::vector<BatchCase>& cases);

struct BatchOptions {
    std::filesystem::path program; // the hfdem binary the children run
    std::filesystem::path out_dir;
    int jobs = 1;    // child processes at a time
    int threads = 1; // --threads of each child
    bool quiet = false;
    // How the progress lines begin; a rank of an MPI batch names itself ("[cases rank 2]").
    std::string progress_tag = "[cases]";
    bool ascii_vtk = false; // --ascii-vtk to each child
    // 0 to go on, or the signal that asks the batch to stop: no new case starts, the
    // running ones get the signal once (they write their partial reports) and the batch
    // waits for them. Unset: never stop early.
    std::function<int()> stop_signal;
};

struct BatchOutcome {
    int started = 0;
    int skipped = 0; // already finished
    int failed = 0;
    int stop_signal = 0; // the signal that stopped the batch, 0 if it ran to its end
};

// Runs the cases not yet finished, `jobs` at a time, each as
// `PROGRAM run CASE --out OUT/<case> --threads T --overwrite [--quiet] [--ascii-vtk]` (or
// `--resume` when OUT/<case> holds a checkpoint; a refused resume starts afresh), its
// stdout discarded and its stderr in OUT/<case>/run.log, and records how each ended in
// OUT/<case>/batch.json.
BatchOutcome run_case_batch(const std::vector<BatchCase>& cases, const BatchOptions& options);

} // namespace hfdem
