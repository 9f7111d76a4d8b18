#pragma once

#include "mechanics/dashpot_sweep.hpp"
#include "mechanics/pair_force.hpp"
#include "mechanics/stable_time_step.hpp"
#include "model/contacts.hpp"
#include "model/spring_state.hpp"

namespace hfdem {

// Linear frictional contact, no tension, Coulomb limit mu F_n, no shear dashpot while
// sliding, Cundall-Strack contact-point levers l = r - delta/2 [choice, section 4].
// Apart (overlap <= 0): zero force and the shear history is cleared. Updates the spring
// forces of `c` (the contact's, or a broken bond's: the pair's frictional contact).
// With `deferred_dashpots` (the pairwise-implicit scheme) the returned forces are the
// springs' alone and the dashpots that act in this state go into *deferred_dashpots
// (cleared when apart), as in evaluate_bond.
PairForce evaluate_contact(SpringState& c, const PairKinematics& k, double radius_i,
                           double radius_j, double friction, double dt,
                           DashpotLink* deferred_dashpots = nullptr);

// A candidate contact's springs and dashpots as the time-step estimate sees them,
// counted as if touching (the step must hold when it closes), the shear force's levers
// the radii. `normal` points from i to j.
inline CouplingStiffness time_step_coupling(const Contact& contact, double radius_i,
                                            double radius_j, Vec2 normal) {
    return {contact.i,
            contact.j,
            contact.normal_stiffness,
            contact.shear_stiffness,
            0.0,
            contact.normal_damping,
            contact.shear_damping,
            radius_i,
            radius_j,
            normal};
}

// A particle against a rigid wall (mirror half-bond of section 4). `overlap` is
// r - distance to the wall, `normal` points from the wall into the particle,
// `relative_velocity` is v_particle - v_wall. Returns the force on the particle and
// its moment in force_on_j / moment_j.
PairForce evaluate_wall_contact(SpringState& c, double overlap, Vec2 normal, Vec2 relative_velocity,
                                double spin, double radius, double friction, double dt,
                                DashpotLink* deferred_dashpots = nullptr);

} // namespace hfdem
