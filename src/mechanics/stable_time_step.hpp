#pragma once

#include "model/particles.hpp"

#include <cstdint>
#include <vector>

namespace hfdem {

// The springs and dashpots one interaction puts between two particles (or a
// particle and a wall, j = -1), as seen by the time-step estimate.
struct CouplingStiffness {
    std::int32_t i = 0;
    std::int32_t j = -1; // -1: a wall (infinite mass)
    double normal_stiffness = 0.0;
    double shear_stiffness = 0.0;
    double rotational_stiffness = 0.0;
    double normal_damping = 0.0;
    double shear_damping = 0.0;
    double lever_i = 0.0; // arm of the shear force about i's centre (d/2, or the contact lever)
    double lever_j = 0.0;
};

// Largest stable step of the leapfrog scheme with dashpots on the lagged velocity.
// For one mode with stiffness-to-inertia w^2 and damping-to-inertia g, the scheme
// x+ = 2x - x- - dt^2 w^2 x - dt g (x - x-) is stable iff dt^2 w^2 + 2 dt g < 4, i.e.
// dt < (sqrt(g^2 + 4 w^2) - g) / w^2. w^2 and g are bounded per particle and per degree
// of freedom (translation, rotation) by Gershgorin row sums of M^-1/2 K M^-1/2 and
// M^-1/2 C M^-1/2, which for the rotational rows is the estimate of spec section 5
// (sum_c C_s (d/2)^2 (1/J_i + 1/sqrt(J_i J_j))) extended with the translation coupling.
// The result carries no safety factor.
double stable_time_step(const Particles& particles,
                        const std::vector<CouplingStiffness>& couplings);

} // namespace hfdem
