#pragma once

// What the permeability test keeps besides the simulation, as plain data: with the
// SimulationState it is the test's checkpoint (its "permeability" section), so that a
// test stopped in any phase continues to the results of an uninterrupted one.

#include "analysis/settling.hpp"
#include "analysis/steady_flow.hpp"
#include "io/checkpoint.hpp"
#include "io/snapshot_files.hpp"
#include "scenarios/confinement.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace hfdem {

enum class PermeabilityPhase : std::uint8_t { confinement, frozen, settling, settled, finished };

// One fluid-only step of a steady-state phase (a row of timeseries.csv), in SI.
struct PermeabilitySample {
    PermeabilityPhase phase = PermeabilityPhase::frozen; // frozen or settled
    std::int64_t fluid_step = 0;                         // of its phase, from 1
    double fluid_time = 0.0;                             // s, the fluid's clock
    double fluid_dt = 0.0;                               // s, the step's length
    double inflow = 0.0;                                 // m^3/s through the left side
    double outflow = 0.0;                                // m^3/s through the right side
    double permeability = 0.0;                           // m^2, E26 of the mean flow
    double balance_relative_error = 0.0;
    double stored_volume = 0.0; // m^3
};

// A steady-state phase: fluid-only steps growing geometrically until the flow is steady.
struct SteadyPhaseState {
    std::int64_t steps = 0;
    double dt = 0.0;         // s, the next step's length
    double start_time = 0.0; // s, the fluid's clock at the phase's start
    SteadyFlow detector;
    double inflow = 0.0; // m^3/s after the last step
    double outflow = 0.0;
    bool steady = false;
};

// E26's geometry: the flow across the specimen.
struct FlowGeometry {
    double length = 0.0; // W, along the flow (x)
    double height = 0.0; // H
    double thickness = 1.0;
    double pressure_drop = 0.0; // P_in - P_out
};

struct PermeabilityRecorder {
    PermeabilityPhase phase = PermeabilityPhase::confinement;
    double porosity = 0.0;
    double stable_time_step = 0.0;
    std::vector<std::int32_t> borehole_ring;
    ConfinementState confinement;
    FlowGeometry geometry;
    std::vector<PermeabilitySample> samples;
    SteadyPhaseState frozen;        // phase 1, on the skeleton as consolidated
    double frozen_fluid_time = 0.0; // s phase 1 took to steady state
    std::int64_t settle_origin = 0; // the engine's step count at the start of phase 2
    std::int64_t coupled_steps = 0;
    KineticSettling settling;
    bool skeleton_settled = false;
    SteadyPhaseState settled; // phase 3, after the skeleton settled
    std::vector<SnapshotEntry> snapshots;
};

inline constexpr std::string_view permeability_section_name = "permeability";
inline constexpr std::uint32_t permeability_section_version = 1;

ScenarioSection permeability_section(const PermeabilityRecorder& recorder);
PermeabilityRecorder read_permeability_section(const Checkpoint& checkpoint,
                                               const std::string& file_name);

} // namespace hfdem
