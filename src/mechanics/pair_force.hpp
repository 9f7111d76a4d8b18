#pragma once

#include "core/vec2.hpp"

namespace hfdem {

// What one interaction (bond, contact) does to its two particles in one step.
// The force on i is always -force_on_j (Newton's third law); the moments differ.
struct PairForce {
    Vec2 force_on_j;
    double moment_i = 0.0;
    double moment_j = 0.0;
};

// Relative motion of particle j with respect to particle i (spec section 1).
struct PairKinematics {
    Vec2 normal;             // n, unit vector from i to j
    double distance = 0.0;   // d = |x_j - x_i|
    double normal_velocity;  // (v_j - v_i) . n, > 0 when separating
    double sliding_velocity; // (v_j - v_i) . s (the translational part of v_s)
    double spin_i = 0.0;
    double spin_j = 0.0;
};

inline PairKinematics pair_kinematics(Vec2 xi, Vec2 xj, Vec2 vi, Vec2 vj, double wi, double wj) {
    const Vec2 delta = xj - xi;
    const double d = norm(delta);
    const Vec2 n = delta / d;
    const Vec2 dv = vj - vi;
    return {n, d, dot(dv, n), dot(dv, perp(n)), wi, wj};
}

} // namespace hfdem
