#pragma once

#include "mechanics/stable_time_step.hpp"
#include "model/particles.hpp"

#include <vector>

namespace hfdem {

// The largest eigenvalue of M^-1/2 K M^-1/2, the springs' stiffness K (normal, shear and
// rotational springs of every coupling, with the shear levers) over the masses and
// inertias M, by Lanczos iteration (docs/damping-and-time-step.md, "The spectral
// estimate"). The coupling normals must be set. Deterministic: a fixed start vector and
// sums in a fixed order.
struct SpectralBound {
    double largest_eigenvalue = 0.0; // the top Ritz value plus its residual bound, 1/s^2
    double ritz_value = 0.0;         // the top Ritz value alone
    double residual = 0.0;           // the bound |beta_k y_k| on its distance to an eigenvalue
    int iterations = 0;
};
SpectralBound spectral_stiffness_bound(const Particles& particles,
                                       const std::vector<CouplingStiffness>& couplings,
                                       int max_iterations = 120, double relative_tolerance = 1e-4);

// The undamped leapfrog limit from it, 2 / sqrt(lambda), never smaller than the
// row-sum bound `row_sum_step` (a Gershgorin bound on the same lambda: it holds the
// eigenvalue below it, so a larger lambda can only come from rounding).
double spectral_time_step(const Particles& particles,
                          const std::vector<CouplingStiffness>& couplings, double row_sum_step);

} // namespace hfdem
