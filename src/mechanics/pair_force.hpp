#pragma once

#include "core/vec2.hpp"

#include <bit>
#include <cstdint>

namespace hfdem {

// What one interaction (bond, contact) does to its two particles in one step.
// The force on i is always -force_on_j (Newton's third law); the moments differ.
struct PairForce {
    Vec2 force_on_j;
    double moment_i = 0.0;
    double moment_j = 0.0;

    // The force and moment on one end, side 0 (i) or 1 (j), without a branch: the
    // side of an incidence entry follows no pattern a branch predictor learns. Both
    // are exact: (-1) f is -f, and the moment is the bits of moment_i or moment_j.
    Vec2 force_on(std::int32_t side) const {
        return static_cast<double>(2 * side - 1) * force_on_j;
    }
    double moment_on(std::int32_t side) const {
        const std::uint64_t take_j = -static_cast<std::uint64_t>(side);
        return std::bit_cast<double>((std::bit_cast<std::uint64_t>(moment_i) & ~take_j) |
                                     (std::bit_cast<std::uint64_t>(moment_j) & take_j));
    }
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
