#pragma once

#include "fluid/domain_inventory.hpp"
#include "model/walls.hpp"

#include <array>

namespace hfdem {

// A running sum with Neumaier compensation: millions of tiny step volumes added to a
// growing total keep their round-off at the level of one addition.
struct CompensatedSum {
    double sum = 0.0;
    double compensation = 0.0;
    void add(double v);
    double value() const { return sum + compensation; }
};

// The global fluid balance (spec section 8): what came in, what left through each side,
// and what the domains store. Every volume the pressure update moves is booked here and
// in the inventory with the same number, so
//   injected - outflow - (stored - stored_at_start) = 0 to round-off.
struct FluidBalance {
    CompensatedSum injected;                 // m^3, cumulative
    std::array<CompensatedSum, 4> outflow{}; // per WallSide, m^3, positive out of the specimen
    double stored_at_start = 0.0;            // sum of V_f at start()

    // Zeroes the totals and takes the inventory's sum of V_f as the start.
    void start(const DomainInventory& inventory);
    void add_injected(double volume) { injected.add(volume); }
    void add_outflow(WallSide side, double volume) { outflow[static_cast<int>(side)].add(volume); }
};

struct FluidBalanceReport {
    double injected = 0.0;
    std::array<double, 4> outflow{}; // per WallSide
    double total_outflow = 0.0;
    double stored = 0.0;         // sum of V_f now
    double stored_change = 0.0;  // stored - stored_at_start
    double residual = 0.0;       // injected - total_outflow - stored_change, m^3
    double relative_error = 0.0; // |residual| / max(injected, sum |outflow|, |stored_change|)
};

FluidBalanceReport evaluate_fluid_balance(const FluidBalance& balance,
                                          const DomainInventory& inventory);

} // namespace hfdem
