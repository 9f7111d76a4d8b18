#pragma once

#include <optional>
#include <string>

#include "simulation/simulation.hpp"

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
// runaway kinetic energy, particles outside the active walls. Returns the first
// problem found, or nothing when the state is healthy. O(particles + bonds).
std::optional<Diagnosis> check_numerical_health(const Simulation& simulation,
                                                const HealthLimits& limits);

} // namespace hfdem
