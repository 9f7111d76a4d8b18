#pragma once

// Detector of steady flow through a specimen (the permeability test, spec section 12):
// plain data, fed the inflow and outflow after each fluid step.

#include <cmath>

namespace hfdem {

// Steady when the inflow is positive, equals the outflow and no longer changes from
// the previous step, both within tolerance x |Q_in|.
struct SteadyFlow {
    double tolerance = 1e-4;
    double previous_inflow = 0.0;

    bool observe(double inflow, double outflow) {
        const double band = tolerance * std::abs(inflow);
        const bool steady = inflow > 0.0 && std::abs(inflow - outflow) <= band &&
                            std::abs(inflow - previous_inflow) <= band;
        previous_inflow = inflow;
        return steady;
    }
};

} // namespace hfdem
