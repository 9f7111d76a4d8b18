#pragma once

// The keys every scenario's summary.json starts with.

#include "io/case_config.hpp"
#include "io/summary.hpp"
#include "simulation/simulation.hpp"

namespace hfdem {

// scenario, title, hfdem_version, particles, bonds, porosity (of the packing).
void add_specimen_keys(Summary& summary, const CaseConfig& config, const Simulation& simulation,
                       double porosity);

// steps, time_step_s, stable_time_step_s (the set-up's estimate, before the safety
// factor) and time_step_estimate (how it was found, "auto" resolved).
void add_time_step_keys(Summary& summary, const CaseConfig& config, const Simulation& simulation,
                        double stable_time_step);

} // namespace hfdem
