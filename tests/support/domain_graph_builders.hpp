#pragma once

// Builders of small domain graphs for the pressure-solver tests.

#include "fluid/pressure_solver.hpp"

#include <vector>

namespace hfdem::test {

constexpr double fluid_bulk_modulus = 2e9; // K_f of the reference fluids, Pa

// A channel list under construction.
struct Channels {
    std::vector<int> a, b;
    std::vector<double> c;
    void add(int i, int j, double conductance) {
        a.push_back(i);
        b.push_back(j);
        c.push_back(conductance);
    }
    DomainGraph graph(int domains) const { return {domains, a, b}; }
};

inline InventoryParameters full_start() {
    InventoryParameters p;
    p.initial_saturation = 1.0;
    return p;
}

// Saturated domains of apparent volume vr[d] at pressure p[d].
inline DomainInventory saturated(const std::vector<double>& vr, const std::vector<double>& p) {
    DomainInventory inv;
    inv.initialise(vr, full_start(), fluid_bulk_modulus);
    for (std::size_t d = 0; d < vr.size(); ++d)
        inv.fill_to_pressure(static_cast<int>(d), p[d]);
    return inv;
}

inline PressureSolverOptions
with(FluidScheme scheme, FluidLinearSolver solver = FluidLinearSolver::conjugate_gradient) {
    PressureSolverOptions o;
    o.scheme = scheme;
    o.linear_solver = solver;
    return o;
}

} // namespace hfdem::test
