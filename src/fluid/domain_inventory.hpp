#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace hfdem {

// How a rock domain's pore capacity V_p follows its apparent volume V_r (spec section
// 8; docs/fluid-model.md, "Pore capacity").
enum class PoreCapacity : std::uint8_t {
    // V_p = V_r - V_s with V_s = (1 - phi) V_r0 fixed: the particles are rigid, so an
    // opening is void to be filled one for one (E17's dV_r); the default.
    skeleton,
    // V_p = phi V_r: the source's saturation E18 read literally, an opening adds only
    // phi dV_r of capacity.
    porosity,
};

// Modelling choices of the inventory (spec section 8, [choice] reading of E17-E18).
struct InventoryParameters {
    double porosity = 0.002;         // phi: the assumed porosity (Table 1 lists 0.2 %)
    double initial_saturation = 0.1; // S_0: V_f = S_0 phi V_r0 in every rock domain
    double floor_fraction = 0.1;     // eps: the pore capacity never falls below eps phi V_r0
    PoreCapacity pore_capacity = PoreCapacity::skeleton;
};

enum class DomainKind : std::uint8_t {
    rock,   // a pore domain between particles: V_s = (1 - phi) V_r0
    cavity, // an open cavity (the borehole): V_s given by the caller, starts full at 0 Pa
};

// DomainInventory::porosity_capacity under `params`.
inline double porosity_capacity(const InventoryParameters& params) {
    return params.pore_capacity == PoreCapacity::porosity ? params.porosity : 0.0;
}

// Events of the floor rule and of the capacity change, cumulative since initialise().
struct InventoryCounters {
    std::int64_t floor_hits = 0;               // updates in which a domain's V_s was reset
    std::int64_t floor_domains = 0;            // distinct domains that ever hit the floor
    std::int64_t saturated_without_inflow = 0; // unsaturated -> saturated by V_p shrinking
    double capacity_change = 0.0; // sum of V_p changes by V_r updates (skeleton term of E17)
    double floor_capacity = 0.0;  // the part of capacity_change added back by the floor
};

// The inventory is updated in fixed blocks of this many domains: each block sums its
// counters in domain order and the blocks are added in order, so the counters are the
// same on any number of threads and whichever domains of a block are updated.
inline constexpr std::size_t inventory_update_block = 2048;

// V_p rounded to a multiple of `quantum` (a power of two; 0: V_p itself). The capacity
// change is summed from these: differences of multiples of one power of two below
// 2^53 quanta add up without rounding, so the sum telescopes exactly, whatever the order
// and the steps at which a domain is updated (docs/fluid-model.md).
inline double quantised_capacity(double pore, double quantum) {
    return quantum > 0.0 ? std::nearbyint(pore / quantum) * quantum : pore;
}

// The fluid inventory of every domain, one array per field (plain data like Particles).
// Fluid is counted only in fluid_volume: every flow moves volume from one entry to
// another (or to/from a boundary or the injection), so the global balance is exact.
//
//   V_p = V_r - V_s                      pore capacity
//   saturated  (V_f >= V_p):  P = K_f (V_f - V_p) / V_r,  S = 1     (E17)
//   unsaturated (V_f < V_p):  P = 0,                     S = V_f / V_p (E18)
//
// Whoever edits fluid_volume or solid_volume directly (a merge adds V_f, V_s and
// floor_volume; a split shares them out by area) calls refresh_pressures() afterwards.
struct DomainInventory {
    std::vector<double> fluid_volume;    // V_f, m^3
    std::vector<double> solid_volume;    // V_s, m^3 (non-pore part)
    std::vector<double> apparent_volume; // V_r = polygon area x t, m^3 (latest update)
    std::vector<double> floor_volume;    // eps (V_r0 - V_s0) = eps phi V_r0 for rock, m^3
    std::vector<double> pressure;        // P, Pa (derived; refresh_pressures)
    std::vector<DomainKind> kind;
    std::vector<std::uint8_t> hit_floor;     // 1 once the domain has hit the floor
    std::vector<std::uint8_t> saturated_dry; // 1 once it saturated without inflow
    double bulk_modulus = 2.0e9;             // K_f, Pa
    InventoryCounters counters;
    std::vector<InventoryCounters> block_counters; // scratch of update_apparent_volumes
    // The resolution of counters.capacity_change (a power of two, m^3; 0: unrounded).
    // Set by the owner (FluidCoupling: 2^-53 of the specimen's volume, rounded up to a
    // power of two), not saved: the counter then sums exactly (quantised_capacity).
    double capacity_quantum = 0.0;
    // phi under PoreCapacity::porosity (a rock domain's V_s follows (1 - phi) V_r), 0
    // under skeleton. Set by initialise(), not saved: a restored owner sets it again.
    double porosity_capacity = 0.0;

    std::size_t size() const { return fluid_volume.size(); }

    // All domains rock at the fluid switch-on: V_r0 = apparent_volume, V_s = (1 - phi)
    // V_r0, V_f = S_0 (V_r0 - V_s). Throws std::invalid_argument on bad parameters or a
    // non-positive volume.
    void initialise(std::span<const double> apparent_volume0, const InventoryParameters& params,
                    double fluid_bulk_modulus);

    // Makes domain d an open cavity with non-pore part `solid` (the ring particles'
    // area inside the polygon, x t): V_p is the true cavity, filled (V_f = V_p, 0 Pa).
    // Its floor is eps times that cavity.
    void make_open_cavity(int d, double solid, const InventoryParameters& params);

    // Sets the apparent volumes of this step (from the current particle positions),
    // applies the floor and refreshes the pressures. Allocation-free in steady state;
    // parallel over fixed blocks of domains, with the same results on any number of
    // threads. Throws SimulationError on a non-positive or non-finite volume.
    void update_apparent_volumes(std::span<const double> apparent);
    // The same rule for one domain (apparent > 0, unchecked), its events added to
    // `events`: the floor, saturation without inflow, the pressure.
    void update_apparent_volume(std::size_t d, double apparent, InventoryCounters& events);

    // Sets V_f so that domain d is saturated at pressure p >= 0 (tests, a saturated start).
    void fill_to_pressure(int d, double p);

    // Recomputes every pressure from the inventory (after V_f or V_s changed).
    void refresh_pressures();

    // Under PoreCapacity::porosity, a rock domain's V_s := (1 - phi) V_r (V_p = phi V_r);
    // nothing under skeleton. After every change of apparent_volume[d].
    void follow_capacity_rule(std::size_t d) {
        if (porosity_capacity > 0.0 && kind[d] == DomainKind::rock)
            solid_volume[d] = (1.0 - porosity_capacity) * apparent_volume[d];
    }

    double pore_volume(std::size_t d) const { return apparent_volume[d] - solid_volume[d]; }
    bool saturated(std::size_t d) const { return fluid_volume[d] >= pore_volume(d); }
    double saturation(std::size_t d) const;
    double stored_volume() const; // sum of V_f (compensated)
    // How much V_r can fall before an update of an unsaturated domain has an event (it
    // hits the floor or saturates without inflow): V_p - max(V_f, floor). <= 0 for a
    // saturated domain or one at its floor.
    double event_margin(std::size_t d) const {
        return pore_volume(d) - std::max(fluid_volume[d], floor_volume[d]);
    }
};

// P from one domain's inventory (E17 with the saturation switch of E18).
inline double inventory_pressure(double fluid, double pore, double apparent, double bulk_modulus) {
    return fluid >= pore ? bulk_modulus * (fluid - pore) / apparent : 0.0;
}

// Inline: the fluid stage's per-domain pass (apparent_volumes.cpp) calls it for every
// domain it updates.
inline void DomainInventory::update_apparent_volume(std::size_t d, double apparent,
                                                    InventoryCounters& events) {
    const double pore_old = pore_volume(d);
    const bool was_saturated = fluid_volume[d] >= pore_old;
    apparent_volume[d] = apparent;
    follow_capacity_rule(d);
    double pore = pore_volume(d);
    if (pore < floor_volume[d]) { // the floor [choice]: V_s := V_r - eps phi V_r0
        solid_volume[d] = apparent_volume[d] - floor_volume[d];
        const double floored = pore_volume(d);
        events.floor_capacity += floored - pore;
        pore = floored;
        ++events.floor_hits;
        if (hit_floor[d] == 0) {
            hit_floor[d] = 1;
            ++events.floor_domains;
        }
    }
    events.capacity_change +=
        quantised_capacity(pore, capacity_quantum) - quantised_capacity(pore_old, capacity_quantum);
    if (!was_saturated && fluid_volume[d] >= pore) {
        ++events.saturated_without_inflow;
        saturated_dry[d] = 1;
    }
    pressure[d] = inventory_pressure(fluid_volume[d], pore, apparent_volume[d], bulk_modulus);
}

} // namespace hfdem
