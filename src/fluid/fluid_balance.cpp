#include "fluid/fluid_balance.hpp"

#include <algorithm>
#include <cmath>

namespace hfdem {

void CompensatedSum::add(double v) {
    const double t = sum + v;
    compensation += std::abs(sum) >= std::abs(v) ? (sum - t) + v : (v - t) + sum;
    sum = t;
}

void FluidBalance::start(const DomainInventory& inventory) {
    injected = {};
    outflow = {};
    stored_at_start = inventory.stored_volume();
}

FluidBalanceReport evaluate_fluid_balance(const FluidBalance& balance,
                                          const DomainInventory& inventory) {
    FluidBalanceReport r;
    r.injected = balance.injected.value();
    double outflow_magnitude = 0.0;
    for (int s = 0; s < 4; ++s) {
        r.outflow[s] = balance.outflow[s].value();
        r.total_outflow += r.outflow[s];
        outflow_magnitude += std::abs(r.outflow[s]);
    }
    r.stored = inventory.stored_volume();
    r.stored_change = r.stored - balance.stored_at_start;
    r.residual = r.injected - r.total_outflow - r.stored_change;
    // Relative to the largest flow total: the error the balance is meant to expose.
    const double scale =
        std::max({std::abs(r.injected), outflow_magnitude, std::abs(r.stored_change)});
    r.relative_error = scale > 0.0 ? std::abs(r.residual) / scale : 0.0;
    return r;
}

} // namespace hfdem
