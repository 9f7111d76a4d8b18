#include "mechanics/contact_law.hpp"

#include <algorithm>
#include <cmath>

namespace hfdem {

namespace {
// Normal and shear force of a linear frictional contact given its overlap and
// relative velocities; updates the history in `c`.
struct ContactForces {
    double normal;
    double shear;
};

// With `deferred` the dashpots are left out and their damping constants (those acting in
// this state) written to deferred->normal_damping / shear_damping / normal_force_floor.
ContactForces frictional_forces(SpringState& c, double overlap, double normal_velocity,
                                double shear_velocity, double friction, double dt,
                                DashpotLink* deferred) {
    c.normal_force = c.normal_stiffness * overlap;
    // No tension: the total normal force (spring + dashpot) is never negative.
    const double fn = deferred != nullptr
                          ? c.normal_force
                          : std::max(0.0, c.normal_force - c.normal_damping * normal_velocity);
    c.shear_force += c.shear_stiffness * shear_velocity * dt;
    const double limit = friction * c.normal_force;
    double fs;
    const bool sliding = std::abs(c.shear_force) >= limit;
    if (sliding) {
        // Sliding: the spring force sits at the Coulomb limit, no shear dashpot.
        c.shear_force = std::copysign(limit, c.shear_force);
        fs = c.shear_force;
    } else {
        fs = c.shear_force + (deferred != nullptr ? 0.0 : c.shear_damping * shear_velocity);
    }
    if (deferred != nullptr) {
        deferred->normal_damping = c.normal_damping;
        deferred->shear_damping = sliding ? 0.0 : c.shear_damping;
        deferred->normal_force_floor = -c.normal_force;
    }
    return {fn, fs};
}
} // namespace

PairForce evaluate_contact(SpringState& c, const PairKinematics& k, double radius_i,
                           double radius_j, double friction, double dt,
                           DashpotLink* deferred_dashpots) {
    const double overlap = radius_i + radius_j - k.distance;
    if (overlap <= 0.0) {
        c.shear_force = 0.0;
        c.normal_force = 0.0;
        if (deferred_dashpots != nullptr)
            *deferred_dashpots = DashpotLink{};
        return {};
    }
    const double lever_i = radius_i - 0.5 * overlap;
    const double lever_j = radius_j - 0.5 * overlap;
    const double shear_velocity = k.sliding_velocity - (lever_i * k.spin_i + lever_j * k.spin_j);
    if (deferred_dashpots != nullptr) {
        deferred_dashpots->normal = k.normal;
        deferred_dashpots->lever_i = lever_i;
        deferred_dashpots->lever_j = lever_j;
    }
    const auto f = frictional_forces(c, overlap, k.normal_velocity, shear_velocity, friction, dt,
                                     deferred_dashpots);
    PairForce out;
    out.force_on_j = f.normal * k.normal - f.shear * perp(k.normal);
    out.moment_i = lever_i * f.shear;
    out.moment_j = lever_j * f.shear;
    return out;
}

PairForce evaluate_wall_contact(SpringState& c, double overlap, Vec2 normal, Vec2 relative_velocity,
                                double spin, double radius, double friction, double dt,
                                DashpotLink* deferred_dashpots) {
    if (overlap <= 0.0) {
        c.shear_force = 0.0;
        c.normal_force = 0.0;
        if (deferred_dashpots != nullptr)
            *deferred_dashpots = DashpotLink{};
        return {};
    }
    // The wall plays particle i (at rest, infinitely heavy), the particle plays j:
    // n points from the wall to the particle; the contact point is on the wall.
    const double lever = radius - overlap;
    const double shear_velocity = dot(relative_velocity, perp(normal)) - lever * spin;
    const double normal_velocity = dot(relative_velocity, normal);
    if (deferred_dashpots != nullptr) {
        deferred_dashpots->normal = normal;
        deferred_dashpots->lever_i = 0.0;
        deferred_dashpots->lever_j = lever;
    }
    const auto f = frictional_forces(c, overlap, normal_velocity, shear_velocity, friction, dt,
                                     deferred_dashpots);
    PairForce out;
    out.force_on_j = f.normal * normal - f.shear * perp(normal);
    out.moment_j = lever * f.shear;
    return out;
}

} // namespace hfdem
