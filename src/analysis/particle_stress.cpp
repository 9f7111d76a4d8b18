#include "analysis/particle_stress.hpp"

#include "core/constants.hpp"
#include "simulation/simulation.hpp"

#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>

namespace hfdem {

Principal principal_stresses(const StressTensor& s) {
    const double centre = 0.5 * (s.sxx + s.syy);
    const double half_difference = 0.5 * (s.sxx - s.syy);
    const double radius = std::hypot(half_difference, s.sxy);
    // The normal stress on a line at angle a from x is centre + half_difference cos 2a +
    // sxy sin 2a (the tensor's own convention), largest at 2a = atan2(2 sxy, sxx - syy).
    double angle = 0.5 * std::atan2(s.sxy, half_difference);
    if (angle <= -0.5 * pi) // atan2(-0.0, x < 0) = -pi: the same direction as +pi/2
        angle += pi;
    return {centre + radius, centre - radius, angle};
}

StressTensor interaction_stress(Vec2 n, double normal_force, double shear_force, double width,
                                double thickness) {
    // E21: [F_n n (x) n - F_s (n (x) s + s (x) n)] / (D t), s = z x n.
    const double area = width * thickness;
    return {(normal_force * n.x * n.x + 2.0 * shear_force * n.x * n.y) / area,
            (normal_force * n.y * n.y - 2.0 * shear_force * n.x * n.y) / area,
            (normal_force * n.x * n.y - shear_force * (n.x * n.x - n.y * n.y)) / area};
}

namespace {

void add_half(StressTensor& into, const StressTensor& c) {
    into.sxx += 0.5 * c.sxx;
    into.syy += 0.5 * c.syy;
    into.sxy += 0.5 * c.sxy;
}

std::size_t checked_index(std::int32_t index, std::size_t count, const char* what) {
    if (index < 0 || static_cast<std::size_t>(index) >= count)
        throw std::invalid_argument(std::string("particle_stresses: a ") + what +
                                    " names particle " + std::to_string(index) + " of " +
                                    std::to_string(count));
    return static_cast<std::size_t>(index);
}

// One pair record's E21 term, added (halved) to both particles.
void add_pair(std::vector<StressTensor>& out, std::span<const Vec2> position, std::int32_t i,
              std::int32_t j, double normal_force, double shear_force, double width,
              double thickness, const char* what) {
    if (normal_force == 0.0 && shear_force == 0.0)
        return; // apart (or unloaded): contributes zero
    const std::size_t a = checked_index(i, out.size(), what);
    const std::size_t b = checked_index(j, out.size(), what);
    const Vec2 delta = position[b] - position[a];
    const double d = norm(delta);
    if (!(d > 0.0))
        throw std::invalid_argument(std::string("particle_stresses: a loaded ") + what +
                                    " joins particles " + std::to_string(i) + " and " +
                                    std::to_string(j) + " whose centres coincide");
    const StressTensor c =
        interaction_stress(delta / d, normal_force, shear_force, width, thickness);
    add_half(out[a], c);
    add_half(out[b], c);
}

} // namespace

std::vector<StressTensor> particle_stresses(const ParticleStressInputs& inputs) {
    const std::size_t n = inputs.position.size();
    if (inputs.radius.size() != n)
        throw std::invalid_argument("particle_stresses: " + std::to_string(n) + " positions but " +
                                    std::to_string(inputs.radius.size()) + " radii");
    std::vector<StressTensor> out(n);
    // A fixed order (bonds, contacts, wall contacts, each by index): the sums are the same
    // on every run.
    const double w = inputs.shear_weight;
    for (const Bond& b : inputs.bonds)
        add_pair(out, inputs.position, b.i, b.j, b.normal_force, w * b.shear_force, b.width,
                 inputs.thickness, "bond");
    for (const Contact& c : inputs.contacts)
        add_pair(out, inputs.position, c.i, c.j, c.normal_force, w * c.shear_force, c.width,
                 inputs.thickness, "contact");
    for (const WallContact& c : inputs.wall_contacts) {
        if (c.normal_force == 0.0 && c.shear_force == 0.0)
            continue;
        const std::size_t p = checked_index(c.particle, n, "wall contact");
        // The mirror half-bond of spec section 4: n from the wall into the particle (the
        // wall plays i), D = 2 r.
        add_half(out[p],
                 interaction_stress(inward_normal(c.side), c.normal_force, w * c.shear_force,
                                    2.0 * inputs.radius[p], inputs.thickness));
    }
    return out;
}

std::vector<StressTensor> particle_stresses(const Simulation& simulation, double shear_weight) {
    const Particles& particles = simulation.particles();
    return particle_stresses({particles.position, particles.radius, simulation.bonds(),
                              simulation.contacts(), simulation.wall_contacts(),
                              simulation.parameters().rock.thickness, shear_weight});
}

} // namespace hfdem
