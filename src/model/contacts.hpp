#pragma once

#include "model/spring_state.hpp"

#include <cstdint>
#include <vector>

namespace hfdem {

// A candidate unbonded pair from the neighbour search (within r_i + r_j + skin),
// with its frictional-contact history (spec section 4). Stiffness and damping
// depend only on the pair and are cached when the list is built; the shear force is
// history carried across rebuilds, the normal force 0 while apart.
struct Contact : SpringState {
    std::int32_t i = 0; // i < j
    std::int32_t j = 0;
    double width = 0.0; // D (E2), for stresses (E21)
    // Part of the flow network (spec section 8; kept by fluid/fluid_coupling.cpp): set
    // when bonded or touching, cleared once the gap exceeds the separation limit g_s.
    bool adjoining = false;
};

using Contacts = std::vector<Contact>;

} // namespace hfdem
