#include "scenarios/summary_keys.hpp"

#include "hfdem/version.hpp"

namespace hfdem {

void add_specimen_keys(Summary& s, const CaseConfig& config, const Simulation& sim,
                       double porosity) {
    s.value("scenario", scenario_name(config.scenario));
    s.value("title", config.title);
    s.value("hfdem_version", version_string);
    s.value("particles", sim.particles().size());
    s.value("bonds", sim.bonds().size());
    s.value("porosity", porosity);
}

} // namespace hfdem
