#include "scenarios/run_scenario.hpp"

#include "hfdem/version.hpp"
#include "io/atomic_file.hpp"
#include "io/case_values.hpp"
#include "scenarios/hydrofrac.hpp"
#include "scenarios/permeability_test.hpp"
#include "scenarios/platen_test.hpp"
#include "scenarios/specimen_setup.hpp"

#include <fmt/format.h>

namespace hfdem {

namespace {

ScenarioResult run_declared_scenario(const CaseConfig& config, const RunOptions& options) {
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

} // namespace

ScenarioResult run_scenario(const CaseConfig& config, const RunOptions& options) {
    if (!options.output_dir.empty())
        write_file_atomically(
            options.output_dir / resolved_case_file_name,
            resolved_case_toml(config,
                               fmt::format("# The resolved case of a run of hfdem {}: every "
                                           "key, defaults included.\n# Read from {}.\n",
                                           version_string, config.source_file)));
    ScenarioResult result = run_declared_scenario(config, options);
    result.summary["inputs"] = case_entries_json(config);
    return result;
}

void validate_case_with_specimen(const CaseConfig& config) {
    if (!config.time.time_step)
        return;
    (void)build_specimen(config, platen_test_walls); // throws InputError when too large
}

} // namespace hfdem
