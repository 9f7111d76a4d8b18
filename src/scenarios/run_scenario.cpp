#include "scenarios/run_scenario.hpp"

#include "scenarios/hydrofrac.hpp"
#include "scenarios/permeability_test.hpp"
#include "scenarios/platen_test.hpp"
#include "scenarios/specimen_setup.hpp"

namespace hfdem {

ScenarioResult run_scenario(const CaseConfig& config, const RunOptions& options) {
    switch (config.scenario) {
    case ScenarioKind::ucs:
        return run_ucs(config, options);
    case ScenarioKind::brazilian:
        return run_brazilian(config, options);
    case ScenarioKind::permeability:
        return run_permeability(config, options);
    case ScenarioKind::hydrofrac:
        return run_hydrofrac(config, options);
    }
    return {};
}

void validate_case_with_specimen(const CaseConfig& config) {
    if (!config.time.time_step)
        return;
    (void)build_specimen(config, platen_test_walls); // throws InputError when too large
}

} // namespace hfdem
