#pragma once

#include "fluid/channel_law.hpp"
#include "fluid/domain_inventory.hpp"
#include "fluid/fluid_graph.hpp"
#include "fluid/pressure_solver.hpp"
#include "mechanics/stable_time_step.hpp"
#include "model/material.hpp"
#include "packing/packing.hpp"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace hfdem {

enum class ScenarioKind { ucs, brazilian, permeability, hydrofrac };
const char* scenario_name(ScenarioKind kind);
// True for the scenarios that switch the fluid on (they read [fluid]).
constexpr bool scenario_has_fluid(ScenarioKind kind) {
    return kind == ScenarioKind::permeability || kind == ScenarioKind::hydrofrac;
}

// Scenario loading (section 12 tests): platens move at a constant strain rate.
struct LoadingConfig {
    double strain_rate = 0.05;          // 1/s, platen closing speed / specimen height
    double max_strain = 0.02;           // stop when the axial strain reaches this
    double stop_fraction_of_peak = 0.7; // stop once the stress has fallen below this x peak
    double stop_strain_beyond_peak =
        0.2;                       // ... and the strain exceeds the peak strain by this fraction
    double elastic_fit_low = 0.1;  // E and nu from the secant between these fractions
    double elastic_fit_high = 0.5; //   of the peak stress (pre-peak branch)
};

struct TimeConfig {
    double safety_factor = 0.8;      // applied to the automatic stable step
    std::optional<double> time_step; // s; user override, must be <= the stable step
    double density_scaling = 1.0;    // mass scaling factor (quasi-static tests only)
    TimeStepEstimate step_estimate = TimeStepEstimate::automatic; // how the stable step is found
};

struct OutputConfig {
    std::int64_t interval_steps = 1000; // timeseries row every N steps
    // Hydrofrac: a ParaView snapshot every N steps of the injection; 0: none (only the
    // key moments, docs/hydrofrac.md).
    std::int64_t snapshot_interval_steps = 0;
    // Hydrofrac: spacing of the stress-map grids (stress_map_*.csv), m.
    double stress_map_spacing = 1e-3;
};

// Periodic checkpoints (docs/long-runs.md). They never change the results and are left
// out of the case's fingerprint, so a resumed run may use other intervals.
struct CheckpointConfig {
    double interval_wall_s = 300.0;  // every this many seconds of wall time; 0: never
    std::int64_t interval_steps = 0; // every this many steps; 0: never
};

struct NumericsConfig {
    double neighbour_skin_fraction = 0.5;   // Verlet skin as a fraction of r_min
    double servo_gain_fraction = 0.5;       // servo: fraction of the stiffness-limited gain
    double servo_max_step_fraction = 0.002; // servo: largest wall move per step, x r_min
    std::int64_t parallel_min_items = 1024; // loops shorter than this run on one thread
};

// The fluid (spec section 8): channel law, fluid, inventory, outer boundary, scheme.
struct FluidConfig {
    ChannelLawParameters channel;
    FluidProperties fluid;
    InventoryParameters inventory;
    // g_s as a fraction of r_min; at most numerics.neighbour_skin_fraction.
    double separation_limit_fraction = 0.5;
    PressureSolverOptions solver;
    // The flow every this many steps, the storage law and the forces every step
    // (FluidParameters::flow_interval_steps); more than 1 needs the implicit scheme.
    std::int64_t flow_interval_steps = 1;
    // Per WallSide (left, right, bottom, top): drained at 0 Pa unless the case says
    // otherwise (the project's rule for the fracturing cases, docs/fluid-model.md).
    FluidBoundaries boundaries = {FluidBoundary{FluidBoundaryKind::fixed_pressure, 0.0},
                                  FluidBoundary{FluidBoundaryKind::fixed_pressure, 0.0},
                                  FluidBoundary{FluidBoundaryKind::fixed_pressure, 0.0},
                                  FluidBoundary{FluidBoundaryKind::fixed_pressure, 0.0}};
};

// Servo walls on all four sides bring the specimen to a confining stress before the
// test (spec section 6). Zero on both axes: no walls, the specimen stays unloaded.
struct ConfinementConfig {
    double stress_x = 0.0;           // Pa, on the left and right walls
    double stress_y = 0.0;           // Pa, on the bottom and top walls
    std::int64_t ramp_steps = 20000; // the servo targets rise linearly over this many steps
    double max_wall_speed = 0.1;     // m/s: the servo walls move no faster while confining
    double kinetic_fraction = 1e-3;  // equilibrium: kinetic energy below this x wall work...
    double tolerance = 0.01;         // ... and every wall within this fraction of its target...
    std::int64_t check_steps = 500;  // ... at this many consecutive checks this far apart
    std::int64_t checks_in_a_row = 5;
    std::int64_t max_steps = 2000000;
};

// The permeability test (spec section 12).
struct PermeabilityConfig {
    double steady_tolerance = 1e-4; // |Q_in - Q_out| and the change of Q per step, x Q
    double fluid_step_growth = 1.2; // the fluid-only steps grow by this factor
    std::int64_t max_fluid_steps = 2000;
    // Coupled steps with the fluid forces on between the two steady solves, until the
    // skeleton has settled under the seepage forces: the kinetic energy below
    // settle_kinetic_fraction x its peak in the phase, checked every 1000 steps, but at
    // most settle_max_steps. 0: the skeleton stays as consolidated.
    std::int64_t settle_max_steps = 100000;
    double settle_kinetic_fraction = 0.01;
};

// The hydraulic fracturing test (spec sections 6 and 10, docs/hydrofrac.md): the
// borehole is pumped at Q_in = R V_b / K_f until a stop criterion holds.
struct InjectionConfig {
    // R, Pa/s: the rate at which the sealed, rigid borehole's pressure would rise.
    // 1000 MPa/s (1 MPa per ms): 30 MPa take 30 ms, several hundred P-wave transits of
    // the 200 mm specimen (spec section 13), so the mechanics stay quasi-static.
    double pressurizing_rate = 1.0e9;
    // The stop criteria (docs/hydrofrac.md, "When a run ends"); the first that holds at
    // the end of an output interval ends the run. They are not part of the case's
    // fingerprint: a finished run resumed with other criteria continues to the new end.
    //
    // The source's measurement point (spec section 10): the run goes on after the fluid
    // first reaches the outline for fluid_boundary_margin x the injection time it took,
    // so that the pressure's fall after breakdown is on record.
    bool stop_at_fluid_boundary = true;
    double fluid_boundary_margin = 0.1;
    // Stop once the borehole pressure, after its peak, has fallen below this x the peak;
    // 0: off.
    double stop_pressure_fraction = 0.5;
    double max_time = 0.1; // s of simulated time since the start of injection; 0: no limit
    // Stop when a crack lies within one r_max of the specimen's outline.
    bool stop_at_edge = false;
    // The report, not the run: the breakdown is confirmed when the borehole pressure has
    // fallen below (1 - breakdown_confirmation_drop) x its peak after the peak; otherwise
    // the peak is a censored maximum (the run ended before it was known to be one).
    double breakdown_confirmation_drop = 0.1;
};

// Everything a case file says, in SI units (converted once at load).
struct CaseConfig {
    std::string source_file;
    ScenarioKind scenario = ScenarioKind::ucs;
    std::string title;
    PackingParameters packing;
    RockMaterial rock;
    WallMaterial wall;
    DampingParameters damping;
    LoadingConfig loading;
    TimeConfig time;
    OutputConfig output;
    NumericsConfig numerics;
    CheckpointConfig checkpoint;
    FluidConfig fluid;
    ConfinementConfig confinement;
    PermeabilityConfig permeability;
    InjectionConfig injection;
};

// The largest case file the loader reads. A case file is a page of keys (a few KiB);
// a file near this size is something else (a wrong path, a data file), and refusing
// it before parsing bounds what a wrong path costs in time and memory.
inline constexpr std::size_t max_case_file_bytes = std::size_t{4} << 20; // 4 MiB

// A key set over the file's value (`hfdem run CASE --set key=value`, the Python API's
// overrides): `key` dotted as in docs/input-format.md, `value` a TOML value (1.5,
// "text", true), or, when it does not read as one, a string (--set fluid.scheme=explicit).
// The value is checked by the schema like one written in the file; its messages say
// "(set by --set)".
struct CaseOverride {
    std::string key;
    std::string value;
};

// "key=value" split at the first '='; InputError naming --set when there is no '=' or
// no key.
CaseOverride parse_case_override(const std::string& assignment);

// Loads and validates a case file, with `overrides` applied over it. Throws InputError
// listing every problem of the file (file, line, key, value, what was expected);
// unknown keys name the nearest valid key.
CaseConfig load_case_file(const std::string& path, const std::vector<CaseOverride>& overrides = {});
// Same, from text; `file_name` is used in the messages. Text over max_case_file_bytes,
// and text that is not UTF-8 TOML (a binary file, UTF-16) or that the TOML library
// cannot read safely (screen_case_text) are refused before parsing.
CaseConfig parse_case_text(const std::string& text, const std::string& file_name,
                           const std::vector<CaseOverride>& overrides = {});

} // namespace hfdem
