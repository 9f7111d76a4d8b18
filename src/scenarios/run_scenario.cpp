#include "scenarios/run_scenario.hpp"

#include "scenarios/platen_test.hpp"

namespace hfdem {

ScenarioResult run_scenario(const CaseConfig& config, const RunOptions& options) {
    switch (config.scenario) {
    case ScenarioKind::ucs:
        return run_ucs(config, options);
    case ScenarioKind::brazilian:
        return run_brazilian(config, options);
    }
    return {};
}

} // namespace hfdem
