#pragma once

// The engine's state (SimulationState, fluid stage included) in the checkpoint's
// binary form, field by field (docs/long-runs.md, "The format"). A scenario that keeps
// a second state (the hydrofrac's state at the start of the output interval) writes it
// into its own section with the same functions.

#include "io/binary_codec.hpp"
#include "simulation/simulation_state.hpp"

namespace hfdem {

void put_simulation_state(BinaryWriter& w, const SimulationState& state);
// Reads a state and checks what the codec cannot see as malformed (parallel domain
// arrays, particle ids that exist); throws MalformedData.
SimulationState get_simulation_state(BinaryReader& r);

} // namespace hfdem
