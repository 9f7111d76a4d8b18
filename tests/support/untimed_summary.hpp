#pragma once

// A run's summary.json without the session's keys (the wall time, the speed, the path
// of the case file as given, the checkpoint intervals): what two runs of the same case
// must agree on, bit for bit (docs/long-runs.md).

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace hfdem::test {

inline nlohmann::ordered_json untimed_summary(const std::filesystem::path& dir) {
    std::ifstream in(dir / "summary.json");
    auto summary = nlohmann::ordered_json::parse(in);
    for (const char* key : {"wall_time_s", "particle_steps_per_s", "case_file"})
        summary.erase(key);
    // The checkpoint intervals may differ between a run and its resume (not a result).
    if (summary.contains("inputs"))
        for (const char* key : {"checkpoint.interval_wall_s", "checkpoint.interval_steps"})
            summary["inputs"].erase(key);
    return summary;
}

} // namespace hfdem::test
