#pragma once

#include "mechanics/dashpot_sweep.hpp"
#include "mechanics/pair_force.hpp"

namespace hfdem {

// Springs, dashpots and history of one unbonded frictional contact (spec section 4).
struct ContactSpringState {
    double normal_stiffness;
    double shear_stiffness;
    double normal_damping;
    double shear_damping;
    double& shear_force;  // spring shear force, incremental history
    double& normal_force; // spring normal force, written for output and stresses
};

// Linear frictional contact, no tension, Coulomb limit mu F_n, no shear dashpot while
// sliding, Cundall-Strack contact-point levers l = r - delta/2 [choice, section 4].
// Apart (overlap <= 0): zero force and the shear history is cleared.
// With `deferred_dashpots` (the pairwise-implicit scheme) the returned forces are the
// springs' alone and the dashpots that act in this state go into *deferred_dashpots
// (cleared when apart), as in evaluate_bond.
PairForce evaluate_contact(ContactSpringState c, const PairKinematics& k, double radius_i,
                           double radius_j, double friction, double dt,
                           DashpotLink* deferred_dashpots = nullptr);

// A particle against a rigid wall (mirror half-bond of section 4). `overlap` is
// r - distance to the wall, `normal` points from the wall into the particle,
// `relative_velocity` is v_particle - v_wall. Returns the force on the particle and
// its moment in force_on_j / moment_j.
PairForce evaluate_wall_contact(ContactSpringState c, double overlap, Vec2 normal,
                                Vec2 relative_velocity, double spin, double radius, double friction,
                                double dt, DashpotLink* deferred_dashpots = nullptr);

} // namespace hfdem
