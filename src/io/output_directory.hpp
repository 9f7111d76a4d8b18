#pragma once

#include "scenarios/scenario_result.hpp"

#include <filesystem>

namespace hfdem {

// Creates `dir` if needed. Refuses (std::runtime_error) a non-empty directory unless
// `overwrite` is set, so a finished run is never clobbered by accident.
void prepare_output_directory(const std::filesystem::path& dir, bool overwrite);

// Writes summary.json, timeseries.csv, cracks.csv, particles.csv and bonds.csv, each
// atomically.
void write_scenario_result(const std::filesystem::path& dir, const ScenarioResult& result);

} // namespace hfdem
