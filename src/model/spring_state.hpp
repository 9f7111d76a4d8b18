#pragma once

namespace hfdem {

// The springs, dashpots and spring forces that every interaction carries: a bond
// (section 2), an unbonded contact (section 4) and a particle against a wall. The
// pair laws (mechanics/) read and update it, the checkpoint writes it with one codec,
// the time-step estimate reads its stiffnesses and dashpots. Bond, Contact and
// WallContact derive from it, so the fields read the same in each (bond.shear_force).
struct SpringState {
    double normal_stiffness = 0.0; // k_n (E4), N/m
    double shear_stiffness = 0.0;  // k_s (E4), N/m
    double normal_damping = 0.0;   // C_n (E13), N s/m
    double shear_damping = 0.0;    // C_s (E13), N s/m
    double shear_force = 0.0;      // spring shear force F_s, carried incrementally (E6)
    double normal_force = 0.0; // spring normal force of the last evaluation, compression positive
};

} // namespace hfdem
