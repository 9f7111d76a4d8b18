#pragma once

#include "io/case_config.hpp"
#include "scenarios/scenario_result.hpp"

namespace hfdem {

// Runs the scenario the case file declares.
ScenarioResult run_scenario(const CaseConfig& config, const RunOptions& options);

// The checks of a case that need its specimen: a user time step (`time.time_step_s`)
// must not exceed the stable step of the packed, bonded specimen. Packs the specimen
// only when a time step is given; throws InputError naming the key otherwise.
void validate_case_with_specimen(const CaseConfig& config);

} // namespace hfdem
