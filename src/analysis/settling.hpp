#pragma once

// Detectors of a specimen coming to rest (docs/long-runs.md): plain data, fed one check
// at a time.

#include <algorithm>
#include <cstdint>

namespace hfdem {

// Equilibrium of the confinement (spec section 6): every wall within `tolerance` of its
// target stress and the kinetic energy at most kinetic_fraction x the walls' work, at
// checks_in_a_row consecutive checks.
struct ConfinementEquilibrium {
    double tolerance = 0.01;
    double kinetic_fraction = 1e-3;
    std::int64_t checks_in_a_row = 5;
    std::int64_t in_a_row = 0; // consecutive checks that passed so far

    // worst_relative_error: max over the walls of |sigma - target| / target;
    // kinetic_to_work: kinetic energy / the walls' work. True when equilibrium is reached.
    bool observe(double worst_relative_error, double kinetic_to_work) {
        const bool passed =
            worst_relative_error <= tolerance && kinetic_to_work <= kinetic_fraction;
        in_a_row = passed ? in_a_row + 1 : 0;
        return in_a_row >= checks_in_a_row;
    }
};

// The skeleton settled (the permeability test's coupled phase): the kinetic energy at
// most `fraction` x its peak so far, from the `min_checks`-th check on.
struct KineticSettling {
    double fraction = 0.01;
    std::int64_t min_checks = 5;
    double peak_energy = 0.0;
    std::int64_t checks = 0;

    bool observe(double kinetic_energy) {
        ++checks;
        peak_energy = std::max(peak_energy, kinetic_energy);
        return checks >= min_checks && kinetic_energy <= fraction * peak_energy;
    }
};

} // namespace hfdem
