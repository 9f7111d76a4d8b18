#pragma once

#include "io/snapshot_files.hpp"
#include "simulation/simulation.hpp"

#include <string>

namespace hfdem {

// The snapshot (io/snapshot_files.hpp) of the simulation as it is now, shown at `time`.
Snapshot take_snapshot(const Simulation& simulation, std::string label, double time);

} // namespace hfdem
