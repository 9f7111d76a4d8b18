#pragma once

#include "model/spring_state.hpp"

#include <cstdint>
#include <vector>

namespace hfdem {

// One bonded pair, a stable-indexed record (spec section 2). After it breaks the
// record stays and carries the pair's frictional contact (section 4): the pair is
// never handed to the neighbour search again, so its contact history lives here.
// The springs and spring forces (the normal one in total form, E5) are the SpringState.
struct Bond : SpringState {
    std::int32_t i = 0;
    std::int32_t j = 0;
    double rotational_stiffness = 0.0; // k_theta (E4), N m/rad
    double rest_distance = 0.0;        // L0: centre distance at bonding (zero normal force)
    double width = 0.0;                // D (E2), m
    double moment = 0.0;               // M_theta (E7)
    bool intact = true;
    // Part of the flow network (spec section 8; kept by fluid/fluid_coupling.cpp): set
    // when bonded or touching, cleared once the gap exceeds the separation limit g_s.
    bool adjoining = false;
};

using Bonds = std::vector<Bond>;

} // namespace hfdem
