#include "model/particles.hpp"

#include "core/constants.hpp"

namespace hfdem {

void Particles::reserve(std::size_t n) {
    position.reserve(n);
    velocity.reserve(n);
    force.reserve(n);
    radius.reserve(n);
    mass.reserve(n);
    inertia.reserve(n);
    rotation.reserve(n);
    spin.reserve(n);
    moment.reserve(n);
}

int Particles::add(Vec2 centre, double r, double density, double thickness) {
    const double m = density * pi * r * r * thickness;
    position.push_back(centre);
    velocity.push_back({});
    force.push_back({});
    radius.push_back(r);
    mass.push_back(m);
    inertia.push_back(0.5 * m * r * r);
    rotation.push_back(0.0);
    spin.push_back(0.0);
    moment.push_back(0.0);
    return static_cast<int>(radius.size() - 1);
}

} // namespace hfdem
