#include "mechanics/wall_law.hpp"

#include <cmath>

namespace hfdem {

WallContact make_wall_contact(int particle, WallSide side, double mass, const RockMaterial& rock,
                              const WallMaterial& wall, const DampingParameters& damping) {
    const double e_star =
        1.0 / ((1.0 - rock.poisson_ratio * rock.poisson_ratio) / rock.young_modulus +
               (1.0 - wall.poisson_ratio * wall.poisson_ratio) / wall.young_modulus);
    WallContact c;
    c.particle = particle;
    c.side = side;
    c.normal_stiffness = 2.0 * e_star * rock.thickness;
    c.shear_stiffness = rock.stiffness_ratio * c.normal_stiffness;
    c.normal_damping = damping.beta * 2.0 * std::sqrt(2.0 * mass * c.normal_stiffness);
    c.shear_damping = c.normal_damping * std::sqrt(rock.stiffness_ratio);
    return c;
}

CouplingStiffness time_step_coupling(const WallContact& contact, double radius) {
    return {contact.particle,           -1,     contact.normal_stiffness,
            contact.shear_stiffness,    0.0,    contact.normal_damping,
            contact.shear_damping,      radius, 0.0,
            inward_normal(contact.side)};
}

} // namespace hfdem
