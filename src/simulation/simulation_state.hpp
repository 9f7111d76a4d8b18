#pragma once

#include "core/vec2.hpp"
#include "fluid/fluid_coupling.hpp"
#include "fracture/crack.hpp"
#include "mechanics/pair_force.hpp"
#include "model/bonds.hpp"
#include "model/contacts.hpp"
#include "model/particles.hpp"
#include "model/walls.hpp"

#include <cstdint>
#include <vector>

namespace hfdem {

// Everything a Simulation needs to continue bit-identically, as plain data: what
// Simulation::state() hands out and Simulation::restore() takes back. The parameters
// are not here (they come from the case); neither are the tables derived from the
// records (the incidence tables, the bonded-partner table), which restore() rebuilds.
// io/checkpoint.cpp writes and reads it.
struct SimulationState {
    Particles particles; // every field, forces and moments of the last step included
    Walls walls;         // positions, controls, servo targets, forces of the last step
    Bonds bonds;         // with their spring state (and the contact history once broken)
    Contacts contacts;   // the candidate list with its shear history, sorted by (i, j)
    WallContacts wall_contacts;
    CrackCatalogue cracks;
    // What each interaction did in the last step (read by the numerical guard).
    std::vector<PairForce> bond_forces;
    std::vector<PairForce> contact_forces;
    std::vector<PairForce> wall_contact_forces;

    // Neighbour-list bookkeeping: where the particles and walls were at the last
    // rebuild (empty before the first), and whether the next step must rebuild.
    std::vector<Vec2> position_at_rebuild;
    std::vector<double> wall_position_at_rebuild;
    bool neighbours_stale = true;
    std::int64_t neighbour_rebuilds = 0;

    // The fluid stage (enabled = false when the run has no fluid).
    FluidState fluid;

    double time_step = 0.0;
    double stable_time_step_estimate = 0.0;
    double time = 0.0;
    std::int64_t step = 0;
};

} // namespace hfdem
