#pragma once

#include "core/vec2.hpp"
#include "model/material.hpp"
#include "model/particles.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace hfdem {

// The springs and dashpots one interaction puts between two particles (or a
// particle and a wall, j = -1), as seen by the time-step estimate.
struct CouplingStiffness {
    std::int32_t i = 0;
    std::int32_t j = -1; // -1: a wall (infinite mass)
    double normal_stiffness = 0.0;
    double shear_stiffness = 0.0;
    double rotational_stiffness = 0.0;
    double normal_damping = 0.0;
    double shear_damping = 0.0;
    double lever_i = 0.0; // arm of the shear force about i's centre (d/2, or the contact lever)
    double lever_j = 0.0;
    // From i to j (from the wall into the particle); only the spectral estimate uses it.
    Vec2 normal{1.0, 0.0};
};

// How the automatic step is estimated ([time] step_estimate,
// docs/damping-and-time-step.md): row sums (Gershgorin, below: a bound that always
// holds, 2-3 times below the true limit on packed clusters) or the spectral bound of the
// springs (spectral_time_step.hpp; only for the pairwise-implicit dashpots in the
// symmetric sweep, whose limit is the springs' alone); automatic: the spectral bound
// where the damping keeps it, the row sums otherwise.
enum class TimeStepEstimate {
    automatic,
    row_sum,
    spectral,
};
inline constexpr std::array<std::pair<const char*, TimeStepEstimate>, 3> time_step_estimate_names =
    {{{"auto", TimeStepEstimate::automatic},
      {"row_sum", TimeStepEstimate::row_sum},
      {"spectral", TimeStepEstimate::spectral}}};

// Whether the step of this damping is stable up to the springs' own limit, so that the
// spectral estimate is safe: the pairwise-implicit dashpots in the symmetric sweep
// (the forward sweep can grow a vibration from about 0.58 of that limit near a free edge).
inline bool damping_keeps_springs_limit(const DampingParameters& damping) {
    return damping.scheme == DashpotScheme::pairwise_implicit &&
           damping.sweep == DashpotSweep::symmetric;
}

// The estimate a requested one stands for ("auto" resolved).
inline TimeStepEstimate resolved_time_step_estimate(TimeStepEstimate requested,
                                                    const DampingParameters& damping) {
    if (requested != TimeStepEstimate::automatic)
        return requested;
    return damping_keeps_springs_limit(damping) ? TimeStepEstimate::spectral
                                                : TimeStepEstimate::row_sum;
}

// The semi-implicit scheme's split of one shear dashpot between the translations and
// the spins (Cauchy-Schwarz, (a + b)^2 <= f_t a^2 + f_r b^2 for 1/f_t + 1/f_r = 1):
// f_t = C_n / C_s (at least 1.2) makes the shear part on the translations no larger
// than the normal dashpot, so the translations' limit is that of C_n alone; the spins
// take f_r = f_t / (f_t - 1), on the new spin (Simulation::update_integration_gains).
struct DashpotSplit {
    double translation = 1.0; // f_t
    double spin = 1.0;        // f_r
};
inline DashpotSplit dashpot_split(double normal_damping, double shear_damping) {
    const double f_t = shear_damping > 0.0 ? std::max(1.2, normal_damping / shear_damping) : 1.2;
    return {f_t, f_t / (f_t - 1.0)};
}

// Largest stable step of the leapfrog scheme with dashpots on the lagged velocity.
// For one mode with stiffness-to-inertia w^2 and damping-to-inertia g, the scheme
// x+ = 2x - x- - dt^2 w^2 x - dt g (x - x-) is stable iff dt^2 w^2 + 2 dt g < 4, i.e.
// dt < (sqrt(g^2 + 4 w^2) - g) / w^2. w^2 and g are bounded per particle and per degree
// of freedom (translation, rotation) by Gershgorin row sums of M^-1/2 K M^-1/2 and
// M^-1/2 C M^-1/2, which for the rotational rows is the estimate of spec section 5
// (sum_c C_s (d/2)^2 (1/J_i + 1/sqrt(J_i J_j))) extended with the translation coupling.
// The result carries no safety factor. For the semi-implicit dashpot scheme
// (docs/damping-and-time-step.md) the spins' dashpots drop out of the limit (they are
// unconditionally stable), and the translations' g is the block-Gershgorin row sum of
// max(C_n, f_t C_s) on the translations alone. For the pairwise-implicit scheme no
// dashpot enters (g = 0): the springs' undamped limit 2 / w, which the implicit
// dashpots only widen (for one mode, (dt w)^2 < 4 + 2 dt c/m).
double stable_time_step(const Particles& particles, const std::vector<CouplingStiffness>& couplings,
                        DashpotScheme scheme);

} // namespace hfdem
