#pragma once

#include "core/vec2.hpp"

#include <cstddef>
#include <vector>

namespace hfdem {

// The particles (rigid disks) as plain arrays, one per field (spec section 1).
// Velocities and spins live at the half step of the leapfrog integrator.
struct Particles {
    std::vector<Vec2> position;
    std::vector<Vec2> velocity;
    std::vector<Vec2> force; // accumulated each step
    std::vector<double> radius;
    std::vector<double> mass;    // rho pi r^2 t (times the density-scaling factor if used)
    std::vector<double> inertia; // m r^2 / 2
    std::vector<double> rotation;
    std::vector<double> spin;
    std::vector<double> moment; // accumulated each step

    std::size_t size() const { return radius.size(); }
    void reserve(std::size_t n);
    // Appends a particle at rest; returns its index.
    int add(Vec2 centre, double r, double density, double thickness);
};

} // namespace hfdem
