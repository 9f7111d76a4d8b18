#pragma once

#include <cstdint>
#include <vector>

namespace hfdem {

// A candidate unbonded pair from the neighbour search (within r_i + r_j + skin),
// with its frictional-contact history (spec section 4). Stiffness and damping
// depend only on the pair and are cached when the list is built.
struct Contact {
    std::int32_t i = 0; // i < j
    std::int32_t j = 0;
    double normal_stiffness = 0.0;
    double shear_stiffness = 0.0;
    double normal_damping = 0.0;
    double shear_damping = 0.0;
    double width = 0.0;        // D (E2), for stresses (E21)
    double shear_force = 0.0;  // spring shear force, history carried across rebuilds
    double normal_force = 0.0; // spring normal force of the last evaluation (0 if apart)
    // Part of the flow network (spec section 8; kept by fluid/fluid_coupling.cpp): set
    // when bonded or touching, cleared once the gap exceeds the separation limit g_s.
    bool adjoining = false;
};

using Contacts = std::vector<Contact>;

} // namespace hfdem
