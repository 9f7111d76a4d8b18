#pragma once

// The keys every scenario's summary.json starts with.

#include "io/case_config.hpp"
#include "io/summary.hpp"
#include "simulation/simulation.hpp"

namespace hfdem {

// scenario, title, hfdem_version, particles, bonds, porosity (of the packing).
void add_specimen_keys(Summary& summary, const CaseConfig& config, const Simulation& simulation,
                       double porosity);

} // namespace hfdem
