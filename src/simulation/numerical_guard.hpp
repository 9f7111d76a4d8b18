#pragma once

#include "simulation/simulation.hpp"

#include <optional>
#include <string>

namespace hfdem {

// Limits of the numerical health check run after every output interval.
struct HealthLimits {
    // Kinetic energy above this (J) is a blow-up, not physics. A scenario sets it from
    // the work it can have put in (e.g. a multiple of the strain energy at its loads).
    double max_kinetic_energy = 1e300;
    // A particle farther than this outside an active wall has escaped (m).
    double escape_distance = 0.0;
};

// What went wrong, where, and the likely cause, ready to print.
struct Diagnosis {
    std::string what;  // "non-finite velocity", "runaway kinetic energy", ...
    std::string where; // particle/bond id and position
    std::string likely_cause;
    std::string message() const;
};

// Checks the state of `simulation`: NaN/Inf in any particle field or bond force,
// runaway kinetic energy, particles outside the active walls, and (fluid on) a
// non-finite or non-positive domain inventory. Returns the first
// problem found, or nothing when the state is healthy. O(particles + interactions),
// allocation-free when healthy.
std::optional<Diagnosis> check_numerical_health(const Simulation& simulation,
                                                const HealthLimits& limits);

// Default limits of a platen test (UCS, Brazilian), from the specimen's own scales
// (docs/long-runs.md, "Numerical guards", has the measurements):
//   max_kinetic_energy = platen_kinetic_energy_factor x E_s, E_s = sigma^2 / (2 E) x A x t
//     the elastic strain energy of the specimen's solid area A at a uniform stress
//     sigma = max(sigma_c, tau_c), the most a bond carries, with E = E_p. A platen test
//     gets its kinetic energy from the strain energy it releases at failure and the
//     platens' work meanwhile: a fraction of E_s (below 0.5 E_s even in a fast,
//     density-scaled, lightly damped test). A too-large time step need not reach NaN:
//     the unstable bonds break and the unstable contacts throw their particles apart,
//     and the energy levels off at a few E_s (3.8 E_s at 3 x the stable step). The
//     factor 2 lies between: a large multiple such as 1e3 would never trip.
//   escape_distance = platen_escape_radii x r_max: a centre that far beyond a wall
//     has passed a whole largest particle through it, which no wall contact allows.
inline constexpr double platen_kinetic_energy_factor = 2.0;
inline constexpr double platen_escape_radii = 2.0;
HealthLimits platen_health_limits(const Simulation& simulation);

} // namespace hfdem
