#pragma once

// What the hydraulic-fracturing loop keeps besides the simulation, as plain data: with
// the SimulationState it is the run's checkpoint (its "hydrofrac" section), so that a
// run stopped in any phase (confinement, injection, after initiation, after the fluid
// reached the boundary) continues to the results of an uninterrupted one.

#include "analysis/crack_events.hpp"
#include "analysis/fluid_front.hpp"
#include "analysis/peak_tracker.hpp"
#include "io/checkpoint.hpp"
#include "io/snapshot_files.hpp"
#include "scenarios/confinement.hpp"
#include "simulation/simulation_state.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace hfdem {

// One row of the time series, in SI (formatted by the report).
struct HydrofracSample {
    std::int64_t step = 0;
    double time = 0.0;                   // s since the start of the run
    double borehole_pressure = 0.0;      // Pa
    double injected = 0.0;               // m^3
    std::array<double, 4> wall_stress{}; // Pa (left, right, bottom, top); 0 without walls
    std::int64_t cracks_tensile = 0;
    std::int64_t cracks_shear = 0;
    double kinetic_energy = 0.0;         // J
    double fluid_stored = 0.0;           // m^3
    double fluid_outflow = 0.0;          // m^3
    double balance_relative_error = 0.0; //
};

enum class HydrofracPhase : std::uint8_t { confinement, injection, finished };

struct HydrofracRecorder {
    HydrofracPhase phase = HydrofracPhase::confinement;
    // From the specimen set-up, for the summary.
    double porosity = 0.0;
    double stable_time_step = 0.0;
    std::vector<std::int32_t> borehole_ring; // its particles (spec section 7)
    ConfinementState confinement;

    // The start of injection, fixed when the fluid comes on.
    std::int64_t injection_step = 0;
    double injection_time = 0.0;
    std::int64_t cracks_before = 0; // cracks of the confinement
    double borehole_volume = 0.0;   // V_b, m^3
    double injection_rate = 0.0;    // Q_in, m^3/s
    double kirsch_rms_error = 0.0;  // Pa (NaN: no valid sector)
    std::int32_t kirsch_values = 0;
    double saturated_area_before = 0.0; // m^2

    // The injection so far. The samples: one per output interval, the first at its start
    // (the report adds the row of the peak's step).
    std::vector<HydrofracSample> samples;
    PeakTracker peak; // of the borehole pressure
    CrackCounts counts;
    FirstCrack first_crack;
    double initiation_saturated_area = 0.0; // m^2, once first_crack has fired
    // The geometric opening of the cracks just after the first one (once first_crack
    // has fired).
    std::optional<CrackOpening> initiation_opening;
    CrackNearEdge edge;
    FluidAtBoundary fluid_front;
    CrackOpening boundary_opening;                 // once fluid_front has fired
    std::optional<double> boundary_saturated_area; // m^2, once fluid_front has fired
    // A stop criterion met during the interval: the run stops at the interval's end.
    std::string stop_reason;

    // The states that let a moment found late be replayed exactly to its step: at the
    // start of the current output interval, and at the start of the peak's interval.
    SimulationState interval_state;
    SimulationState peak_state;
    bool peak_in_interval = false; // the peak moved during the current interval

    std::vector<SnapshotEntry> snapshots; // written so far
};

inline constexpr std::string_view hydrofrac_section_name = "hydrofrac";
inline constexpr std::uint32_t hydrofrac_section_version = 2;

// The section of a checkpoint taken at the engine's step `current_step`: a saved state
// of that step (the interval's start, at the end of an interval) is the checkpoint's own
// engine state and is not written twice.
ScenarioSection hydrofrac_section(const HydrofracRecorder& recorder, std::int64_t current_step);
// The recorder of a checkpoint (its section, and its engine state for the states that
// were not written twice); CheckpointError naming `file_name` when it is not a hydrofrac
// run's or is malformed.
HydrofracRecorder read_hydrofrac_section(const Checkpoint& checkpoint,
                                         const std::string& file_name);

} // namespace hfdem
