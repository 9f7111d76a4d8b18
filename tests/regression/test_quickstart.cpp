// Regression of the quickstart (examples/quickstart.toml) run by the program: its
// summary.json (less the keys that describe the session, not the results) and its
// cracks.csv (byte for byte) against tests/regression/data/quickstart_summary.json and
// quickstart_cracks.csv.

#include "../support/run_hfdem.hpp"
#include "../support/scratch_directory.hpp"
#include "regression_data.hpp"

#include <algorithm>
#include <cstddef>
#include <gtest/gtest.h>
#include <string>
#include <vector>

using namespace hfdem::regression;

namespace {

const std::string case_file = "examples/quickstart.toml";
const std::string arguments = "--quiet --no-plots --threads 2";
const std::string summary_reference = "quickstart_summary.json";
const std::string cracks_reference = "quickstart_cracks.csv";

// The session's keys: timing, threads, the case path given, the program's version.
const std::vector<std::string> excluded_keys = {"wall_time_s", "threads", "particle_steps_per_s",
                                                "case_file", "hfdem_version"};

std::vector<std::string> lines_of(const std::string& text) {
    std::vector<std::string> lines;
    std::size_t start = 0;
    while (start < text.size()) {
        const std::size_t end = text.find('\n', start);
        if (end == std::string::npos) {
            lines.push_back(text.substr(start));
            break;
        }
        lines.push_back(text.substr(start, end - start));
        start = end + 1;
    }
    return lines;
}

// Where two texts first differ, by line (1-based), for the failure message.
std::string first_difference(const std::string& reference, const std::string& value) {
    const auto a = lines_of(reference), b = lines_of(value);
    for (std::size_t k = 0; k < std::max(a.size(), b.size()); ++k) {
        const std::string ra = k < a.size() ? a[k] : "(no line: the reference ends)";
        const std::string vb = k < b.size() ? b[k] : "(no line: the output ends)";
        if (k >= a.size() || k >= b.size() || a[k] != b[k])
            return fmt::format("first difference at line {} (reference {} lines, output {}):\n"
                               "  reference: {}\n  value:     {}",
                               k + 1, a.size(), b.size(), ra, vb);
    }
    return "the texts differ only in their line endings or final newline";
}

} // namespace

TEST(QuickstartRegression, SummaryAndCracksMatchTheReference) {
    const fs::path out = hfdem::test::scratch_directory("regression", "quickstart");
    const std::string command_line = "run " + (fs::path(HFDEM_SOURCE_DIR) / case_file).string() +
                                     " --out " + (out / "run").string() + " " + arguments;
    const auto outcome = hfdem::test::run_hfdem(command_line);
    ASSERT_EQ(outcome.exit_code, 0) << outcome.output;
    ASSERT_TRUE(fs::is_regular_file(out / "run" / "summary.json")) << outcome.output;
    ASSERT_TRUE(fs::is_regular_file(out / "run" / "cracks.csv")) << outcome.output;

    Json summary = Json::parse(read_text(out / "run" / "summary.json"));
    for (const auto& key : excluded_keys)
        summary.erase(key);
    const Json document = {
        {"description",
         "The quickstart run by the program (hfdem run examples/quickstart.toml --out DIR "
         "--quiet --no-plots --threads 2): its summary.json without the excluded keys, every "
         "other key compared exactly, and its cracks.csv (cracks_file) compared byte for "
         "byte. A change of examples/quickstart.toml is a reason to regenerate."},
        {"tolerance", exact()},
        {"case", case_file},
        {"arguments", arguments},
        {"excluded_keys", excluded_keys},
        {"cracks_file", cracks_reference},
        {"summary", summary}};
    check_against_reference(summary_reference, document);

    const std::string cracks = read_text(out / "run" / "cracks.csv");
    const fs::path cracks_path = data_file(cracks_reference);
    if (regenerating()) {
        rewrite_data_file(cracks_path, cracks);
    } else if (!fs::exists(cracks_path)) {
        ADD_FAILURE() << missing_file_message(cracks_path);
    } else {
        const std::string reference = read_text(cracks_path);
        if (reference != cracks)
            ADD_FAILURE() << cracks_path.string()
                          << ": cracks.csv differs from the reference (byte-exact); "
                          << first_difference(reference, cracks) << "\n"
                          << regenerate_hint();
    }
    fs::remove_all(out);
}
