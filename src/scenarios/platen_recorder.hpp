#pragma once

#include "analysis/peak_tracker.hpp"
#include "core/vec2.hpp"
#include "io/checkpoint.hpp"
#include "simulation/simulation_state.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace hfdem {

// One sample of a platen test (UCS or Brazilian).
struct PlatenSample {
    std::int64_t step = 0;
    double time = 0.0;
    double axial_strain = 0.0;   // platen closure / initial height, compression positive
    double lateral_strain = 0.0; // width change / initial width, expansion positive
    double platen_force = 0.0;   // mean of the two platens' normal forces, N
    double axial_stress = 0.0;   // platen force / (initial width x t), Pa
    std::int64_t cracks_tensile = 0;
    std::int64_t cracks_shear = 0;
    double kinetic_energy = 0.0;
    std::int64_t intact_bonds = 0;
    // The central gauge region's strains (analysis/strain_gauge.hpp), away from the
    // platens and the free sides: compression positive axially, expansion positive
    // laterally; 0 when there is no gauge region.
    double gauge_axial_strain = 0.0;
    double gauge_lateral_strain = 0.0;
};

// What the platen-test loop keeps besides the simulation, as plain data: with the
// SimulationState it is the checkpoint of a platen test (its "platen" section).
struct PlatenRecorder {
    // Reference geometry, measured once on the bonded specimen before loading.
    double height0 = 0.0;      // platen distance, m
    double width0 = 0.0;       // distance between the edge-chain gauges, m
    double loaded_width = 0.0; // specimen width carrying the platen force, m
    std::vector<std::int32_t> gauge_left, gauge_right; // edge-chain particles
    std::vector<std::int32_t> gauge_region;            // the central gauge's particles
    std::vector<Vec2> gauge_reference;                 // and their initial positions
    // From the specimen set-up, for the summary.
    double porosity = 0.0;
    double stable_time_step = 0.0;

    std::vector<PlatenSample> samples; // the time series so far, one per output interval
    PeakTracker peak;                  // of the axial stress; its step is the sample index
    std::string stop_reason;           // empty while the test runs
    // The engine's state at the peak sample (kept at each new running peak), for the
    // peak's snapshot, taken once the test has ended.
    SimulationState peak_state;
};

inline constexpr std::string_view platen_section_name = "platen";
inline constexpr std::uint32_t platen_section_version = 2;

ScenarioSection platen_section(const PlatenRecorder& recorder);
// The recorder of a checkpoint's section; CheckpointError (naming `file_name`) when the
// section is not a platen test's or is malformed (a gauge or peak naming what does not
// exist among `particles` particles and the samples).
PlatenRecorder read_platen_section(const ScenarioSection& section, std::size_t particles,
                                   const std::string& file_name);

} // namespace hfdem
