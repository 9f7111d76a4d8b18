#pragma once

#include "mechanics/dashpot_sweep.hpp"
#include "mechanics/pair_force.hpp"
#include "mechanics/stable_time_step.hpp"
#include "model/bonds.hpp"
#include "model/material.hpp"

namespace hfdem {

// Spring constants of a pair from beam theory (E1-E4) and its dashpots (E13).
struct PairSprings {
    double length;               // L = r_i + r_j (E1)
    double width;                // D = 4 r_i r_j / (r_i + r_j) (E2)
    double normal_stiffness;     // k_n = E_p D t / L
    double shear_stiffness;      // k_s = alpha k_n
    double rotational_stiffness; // k_theta = E_p I / L, I = t D^3 / 12
    double normal_damping;       // C_n = beta 2 sqrt(m_ij k_n), m_ij = 2 m_i m_j / (m_i + m_j)
    double shear_damping;        // C_s = C_n sqrt(k_s / k_n)
};

PairSprings pair_springs(double radius_i, double radius_j, double mass_i, double mass_j,
                         const RockMaterial& rock, const DampingParameters& damping);

// A bond between i and j at centre distance `distance` (its rest distance L0).
Bond make_bond(int i, int j, double distance, const PairSprings& springs);

// The bond law of spec section 2, one explicit step: updates the spring state of
// `bond` (F_n total form, F_s and M_theta incremental over dt with the lagged
// velocities) and returns spring + dashpot forces with the conventions of section 2.
// With `deferred_dashpots` the returned forces are the springs' alone and the dashpots
// (E13) go into *deferred_dashpots, for the pairwise-implicit sweep (dashpot_sweep.hpp).
PairForce evaluate_bond(Bond& bond, const PairKinematics& k, double dt,
                        DashpotLink* deferred_dashpots = nullptr);

// The bond's springs and dashpots as the time-step estimate sees them: the shear
// force's levers d/2 (at the rest distance), the rotational spring only while intact
// (a broken bond is the pair's contact). `normal` points from i to j.
inline CouplingStiffness time_step_coupling(const Bond& bond, Vec2 normal) {
    const double half = 0.5 * bond.rest_distance;
    return {bond.i,
            bond.j,
            bond.normal_stiffness,
            bond.shear_stiffness,
            bond.intact ? bond.rotational_stiffness : 0.0,
            bond.normal_damping,
            bond.shear_damping,
            half,
            half,
            normal};
}

// Stresses on the bond's cross-section (E8), spring forces only.
struct BondStress {
    double normal; // sigma, compression positive
    double shear;  // tau
};
inline double bond_area(const Bond& bond, double thickness) {
    return bond.width * thickness; // E3
}
inline BondStress bond_stress(const Bond& bond, double thickness) {
    const double area = bond_area(bond, thickness);
    return {bond.normal_force / area, bond.shear_force / area};
}

} // namespace hfdem
