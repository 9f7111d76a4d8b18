#pragma once

#include <array>
#include <utility>

namespace hfdem {

// Micro-parameters of the rock (spec Table 1), SI units.
struct RockMaterial {
    double density = 2620.0;          // rho, kg/m^3
    double young_modulus = 66e9;      // E_p, Pa (E4)
    double stiffness_ratio = 0.55;    // alpha = k_s / k_n (E4)
    double friction = 0.5;            // mu_p = tan(phi_p) of unbonded contacts (section 4)
    double poisson_ratio = 0.25;      // nu_p, enters the wall law only
    double tensile_strength = 15.8e6; // sigma_c, Pa (E9)
    double shear_strength = 157.5e6;  // tau_c, Pa (E10)
    double thickness = 1.0;           // t, m
};

// The rigid confining walls / platens (section 4, wall law).
struct WallMaterial {
    double young_modulus = 200e9; // E_w
    double poisson_ratio = 0.3;   // nu_w
    double friction = 0.0;        // mu_w
};

// How the integrator treats the dashpot forces (docs/damping-and-time-step.md).
enum class DashpotScheme {
    // The dashpots' pull on each particle's spin taken on its new spin (backward Euler
    // through a per-particle bound D_i), everything else on the lagged velocity: the
    // spins no longer limit the step (spec section 5), the translations do.
    semi_implicit,
    // All dashpots on the lagged velocity v(n - 1/2): the plain explicit scheme, whose
    // step the shear dashpots on the spins limit (spec section 5).
    lagged,
    // Springs explicit, then a sweep over the pairs applying each pair's dashpots by
    // backward Euler on the pair alone (Shardlow's splitting; dashpot_sweep.hpp): no
    // dashpot limits the step, momentum stays exact.
    pairwise_implicit,
};

// The names of the schemes in case files ([damping] scheme) and on benchmark command lines.
inline constexpr std::array<std::pair<const char*, DashpotScheme>, 3> dashpot_scheme_names = {{
    {"semi_implicit", DashpotScheme::semi_implicit},
    {"lagged", DashpotScheme::lagged},
    {"pairwise_implicit", DashpotScheme::pairwise_implicit},
}};

// The order in which the pairwise-implicit scheme applies the pairs' dashpots
// (docs/damping-and-time-step.md, "The sweep's order and the step").
enum class DashpotSweep {
    // Every pair over dt/2 in the sweep's order, then every pair over dt/2 in the reverse
    // order: the sweep's map is then symmetric in the mass inner product, and the step is
    // stable up to the springs' own limit.
    symmetric,
    // Every pair once over dt, in the sweep's order (the scheme as first built): cheaper by
    // half a sweep, but its non-symmetric map can be unstable below the springs' limit
    // (near free edges at beta = 1, from about 0.75 of it).
    forward,
};

inline constexpr std::array<std::pair<const char*, DashpotSweep>, 2> dashpot_sweep_names = {{
    {"symmetric", DashpotSweep::symmetric},
    {"forward", DashpotSweep::forward},
}};

// Viscous dashpots (E13).
struct DampingParameters {
    double beta = 1.0; // multiplies 2 sqrt(m_ij k_n)
    DashpotScheme scheme = DashpotScheme::pairwise_implicit;
    DashpotSweep sweep = DashpotSweep::symmetric; // pairwise_implicit only
};

} // namespace hfdem
