#pragma once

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
};

// What the platen-test loop keeps besides the simulation, as plain data: with the
// SimulationState it is the checkpoint of a platen test (io/checkpoint.hpp).
struct PlatenRecorder {
    // Reference geometry, measured once on the bonded specimen before loading.
    double height0 = 0.0;      // platen distance, m
    double width0 = 0.0;       // distance between the edge-chain gauges, m
    double loaded_width = 0.0; // specimen width carrying the platen force, m
    std::vector<std::int32_t> gauge_left, gauge_right; // edge-chain particles
    // From the specimen set-up, for the summary.
    double porosity = 0.0;
    double stable_time_step = 0.0;

    std::vector<PlatenSample> samples; // the time series so far, one per output interval
    std::size_t peak_index = 0;
    double peak_stress = 0.0;
    std::string stop_reason;   // empty while the test runs
    double wall_seconds = 0.0; // spent in earlier sessions of a resumed run
};

} // namespace hfdem
