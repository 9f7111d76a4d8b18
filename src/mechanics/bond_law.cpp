#include "mechanics/bond_law.hpp"

#include <cmath>
#include <limits>

namespace hfdem {

PairSprings pair_springs(double radius_i, double radius_j, double mass_i, double mass_j,
                         const RockMaterial& rock, const DampingParameters& damping) {
    const double t = rock.thickness;
    const double length = radius_i + radius_j;                          // E1
    const double width = 4.0 * radius_i * radius_j / length;            // E2
    const double area = width * t;                                      // E3
    const double second_moment = t * width * width * width / 12.0;      // E3
    const double kn = rock.young_modulus * area / length;               // E4
    const double ks = rock.stiffness_ratio * kn;                        // E4
    const double kr = rock.young_modulus * second_moment / length;      // E4
    const double pair_mass = 2.0 * mass_i * mass_j / (mass_i + mass_j); // E13
    const double cn = damping.beta * 2.0 * std::sqrt(pair_mass * kn);   // E13
    const double cs = cn * std::sqrt(ks / kn);                          // E13
    return {length, width, kn, ks, kr, cn, cs};
}

Bond make_bond(int i, int j, double distance, const PairSprings& springs) {
    Bond bond;
    bond.i = i;
    bond.j = j;
    bond.normal_stiffness = springs.normal_stiffness;
    bond.shear_stiffness = springs.shear_stiffness;
    bond.rotational_stiffness = springs.rotational_stiffness;
    bond.normal_damping = springs.normal_damping;
    bond.shear_damping = springs.shear_damping;
    bond.rest_distance = distance;
    bond.width = springs.width;
    return bond;
}

PairForce evaluate_bond(Bond& bond, const PairKinematics& k, double dt,
                        DashpotLink* deferred_dashpots) {
    const double half_distance = 0.5 * k.distance; // the d/2 lever of E6 [choice]
    // v_s = (v_j - v_i) . s - (d/2)(omega_i + omega_j)
    const double shear_velocity = k.sliding_velocity - half_distance * (k.spin_i + k.spin_j);

    bond.normal_force = bond.normal_stiffness * (bond.rest_distance - k.distance); // E5, total form
    bond.shear_force += bond.shear_stiffness * shear_velocity * dt;                // E6
    bond.moment += bond.rotational_stiffness * (k.spin_j - k.spin_i) * dt;         // E7

    double fn = bond.normal_force, fs = bond.shear_force;
    if (deferred_dashpots != nullptr) {
        *deferred_dashpots = {k.normal,           half_distance,
                              half_distance,      bond.normal_damping,
                              bond.shear_damping, -std::numeric_limits<double>::infinity()};
    } else {
        fn -= bond.normal_damping * k.normal_velocity; // E13
        fs += bond.shear_damping * shear_velocity;     // E13
    }
    const Vec2 s = perp(k.normal);
    PairForce out;
    out.force_on_j = fn * k.normal - fs * s;
    out.moment_i = half_distance * fs + bond.moment;
    out.moment_j = half_distance * fs - bond.moment;
    return out;
}

} // namespace hfdem
