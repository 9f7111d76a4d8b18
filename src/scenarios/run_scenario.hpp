#pragma once

#include "io/case_config.hpp"
#include "scenarios/scenario_result.hpp"

namespace hfdem {

// Runs the scenario the case file declares.
ScenarioResult run_scenario(const CaseConfig& config, const RunOptions& options);

} // namespace hfdem
