#include "scenarios/summary_keys.hpp"

#include "core/enum_names.hpp"
#include "hfdem/version.hpp"
#include "mechanics/stable_time_step.hpp"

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

void add_time_step_keys(Summary& s, const CaseConfig& config, const Simulation& sim,
                        double stable_time_step) {
    s.value("steps", sim.step_count());
    s.quantity("time_step", sim.time_step(), unit::second);
    s.quantity("stable_time_step", stable_time_step, unit::second);
    s.value("time_step_estimate",
            name_of(time_step_estimate_names,
                    resolved_time_step_estimate(config.time.step_estimate, config.damping)));
}

} // namespace hfdem
