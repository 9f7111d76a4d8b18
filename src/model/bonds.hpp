#pragma once

#include <cstdint>
#include <vector>

namespace hfdem {

// One bonded pair, a stable-indexed record (spec section 2). After it breaks the
// record stays and carries the pair's frictional contact (section 4): the pair is
// never handed to the neighbour search again, so its contact history lives here.
struct Bond {
    std::int32_t i = 0;
    std::int32_t j = 0;
    double normal_stiffness = 0.0;     // k_n (E4), N/m
    double shear_stiffness = 0.0;      // k_s (E4), N/m
    double rotational_stiffness = 0.0; // k_theta (E4), N m/rad
    double normal_damping = 0.0;       // C_n (E13), N s/m
    double shear_damping = 0.0;        // C_s (E13), N s/m
    double rest_distance = 0.0;        // L0: centre distance at bonding (zero normal force)
    double width = 0.0;                // D (E2), m
    double shear_force = 0.0;          // F_s spring (E6), carried incrementally
    double moment = 0.0;               // M_theta (E7)
    double normal_force = 0.0;         // F_n spring, last evaluation (compression positive)
    bool intact = true;
    // Part of the flow network (spec section 8; kept by fluid/fluid_coupling.cpp): set
    // when bonded or touching, cleared once the gap exceeds the separation limit g_s.
    bool adjoining = false;
};

using Bonds = std::vector<Bond>;

} // namespace hfdem
