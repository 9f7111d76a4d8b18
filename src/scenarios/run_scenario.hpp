#pragma once

#include "io/case_config.hpp"
#include "scenarios/scenario_result.hpp"

namespace hfdem {

// Runs the scenario the case file declares. With an output directory, its case.toml
// is the resolved case first (every key, defaults included: io/case_values.hpp), so
// that the run can be repeated without the original file; the summary records the
// same values under "inputs".
ScenarioResult run_scenario(const CaseConfig& config, const RunOptions& options);

// The file name of the resolved case in a run's directory.
inline constexpr const char* resolved_case_file_name = "case.toml";

// The checks of a case that need its specimen: a user time step (`time.time_step_s`)
// must not exceed the stable step of the packed, bonded specimen. Packs the specimen
// only when a time step is given; throws InputError naming the key otherwise.
void validate_case_with_specimen(const CaseConfig& config);

} // namespace hfdem
