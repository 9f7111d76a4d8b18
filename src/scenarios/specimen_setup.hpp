#pragma once

#include "io/case_config.hpp"
#include "packing/packing.hpp"
#include "simulation/simulation.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace hfdem {

// A packed, bonded specimen inside its walls, with the time step chosen.
struct Specimen {
    Packing packing;
    std::unique_ptr<Simulation> simulation;
    double stable_time_step = 0.0; // automatic estimate, before the safety factor
};

// The engine's parameters for the case (materials, damping, skin, servo).
MechanicsParameters mechanics_parameters(const CaseConfig& config);

// The fluid stage's parameters for the case (g_s from its fraction of r_min).
FluidParameters fluid_parameters(const CaseConfig& config);

// The particles of the borehole ring (spec section 7), in packing order; empty when
// the specimen has no borehole.
std::vector<std::int32_t> borehole_ring_particles(const Packing& packing);

// The walls of a confined test: all four when the case confines the specimen, none
// otherwise (left, right, bottom, top).
std::array<bool, 4> confinement_walls(const CaseConfig& config);

// Packs the specimen of the case (spec section 7), turns the disks into particles
// (masses times the density-scaling factor), places the walls at the specimen's
// outline (`active` walls only), bonds every touching pair and sets the time step:
// the user's, which must not exceed the stable one, or safety_factor x stable.
Specimen build_specimen(const CaseConfig& config, const std::array<bool, 4>& active_walls);

} // namespace hfdem
