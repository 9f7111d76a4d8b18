// The fluid inventory of the domains (spec section 8, the [choice] reading of E17-E18):
// capacity, saturation, pressure, the floor and its counters. Expectations by hand.

#include "core/error.hpp"
#include "fluid/domain_inventory.hpp"

#include <bit>
#include <cstdint>
#include <gtest/gtest.h>
#include <omp.h>
#include <stdexcept>
#include <string>
#include <vector>

using namespace hfdem;

namespace {

constexpr double kf = 2e9;    // K_f, Pa
constexpr double phi = 0.002; // assumed porosity
constexpr double s0 = 0.1;    // initial saturation
constexpr double vr0 = 1e-6;  // apparent volume at switch-on, m^3

InventoryParameters params(double eps = 0.1) {
    InventoryParameters p;
    p.porosity = phi;
    p.initial_saturation = s0;
    p.floor_fraction = eps;
    return p;
}

DomainInventory one_domain(double eps = 0.1) {
    DomainInventory inv;
    const std::vector<double> vr = {vr0};
    inv.initialise(vr, params(eps), kf);
    return inv;
}

} // namespace

TEST(DomainInventory, InitialStateFollowsPorosityAndSaturation) {
    const DomainInventory inv = one_domain();
    // V_s = (1 - phi) V_r0, V_p = phi V_r0 = 2e-9, V_f = S_0 phi V_r0 = 2e-10, P = 0.
    EXPECT_NEAR(inv.solid_volume[0], (1.0 - phi) * vr0, 1e-21);
    EXPECT_NEAR(inv.pore_volume(0), phi * vr0, 1e-21);
    EXPECT_NEAR(inv.fluid_volume[0], s0 * phi * vr0, 1e-22);
    EXPECT_NEAR(inv.saturation(0), s0, 1e-12);
    EXPECT_FALSE(inv.saturated(0));
    EXPECT_EQ(inv.pressure[0], 0.0);
    EXPECT_NEAR(inv.floor_volume[0], 0.1 * phi * vr0, 1e-22);
    EXPECT_EQ(inv.kind[0], DomainKind::rock);
}

TEST(DomainInventory, ZeroPressureUntilFullThenCompression) {
    DomainInventory inv = one_domain();
    const double vp = inv.pore_volume(0);
    inv.fluid_volume[0] = 0.999 * vp; // partially saturated: P = 0, S = V_f / V_p
    inv.refresh_pressures();
    EXPECT_EQ(inv.pressure[0], 0.0);
    EXPECT_NEAR(inv.saturation(0), 0.999, 1e-12);
    inv.fluid_volume[0] = vp; // exactly full: saturated at 0 Pa
    inv.refresh_pressures();
    EXPECT_TRUE(inv.saturated(0));
    EXPECT_EQ(inv.pressure[0], 0.0);
    // 1e-12 m^3 more: P = K_f dV / V_r = 2e9 * 1e-12 / 1e-6 = 2 kPa (E17).
    inv.fluid_volume[0] = vp + 1e-12;
    inv.refresh_pressures();
    EXPECT_NEAR(inv.pressure[0], 2e3, 1e-6);
    EXPECT_EQ(inv.saturation(0), 1.0);
}

TEST(DomainInventory, FillToPressureInvertsE17) {
    DomainInventory inv = one_domain();
    inv.fill_to_pressure(0, 5e6);
    // V_f = V_p + V_r P / K_f = 2e-9 + 1e-6 * 5e6 / 2e9 = 2e-9 + 2.5e-9.
    EXPECT_NEAR(inv.fluid_volume[0], 4.5e-9, 1e-21);
    EXPECT_NEAR(inv.pressure[0], 5e6, 1e-6);
    EXPECT_THROW(inv.fill_to_pressure(0, -1.0), std::invalid_argument);
    EXPECT_THROW(inv.fill_to_pressure(1, 1.0), std::invalid_argument);
}

TEST(DomainInventory, ApparentVolumeChangesCapacityOneForOne) {
    DomainInventory inv = one_domain();
    inv.fill_to_pressure(0, 1e6); // V_f - V_p = 1e-6 * 1e6 / 2e9 = 5e-10
    const double vf = inv.fluid_volume[0];
    const double vs = inv.solid_volume[0];
    // Compress the polygon by 1e-10 m^3 (0.005 % of V_r0, well above the floor):
    // V_p drops by the same 1e-10, V_f is unchanged, P = K_f (5e-10 + 1e-10) / (V_r0 - 1e-10).
    const std::vector<double> vr = {vr0 - 1e-10};
    inv.update_apparent_volumes(vr);
    EXPECT_EQ(inv.fluid_volume[0], vf);
    EXPECT_EQ(inv.solid_volume[0], vs);
    EXPECT_NEAR(inv.pressure[0], kf * 6e-10 / (vr0 - 1e-10), 1e-3);
    EXPECT_NEAR(inv.counters.capacity_change, -1e-10, 1e-21);
    EXPECT_EQ(inv.counters.floor_hits, 0);
    // Open it by 3e-10: V_p = phi V_r0 + 2e-10, so the excess of 5e-10 becomes 3e-10.
    const std::vector<double> vr_open = {vr0 + 2e-10};
    inv.update_apparent_volumes(vr_open);
    EXPECT_NEAR(inv.pressure[0], kf * 3e-10 / (vr0 + 2e-10), 1e-3);
    EXPECT_NEAR(inv.counters.capacity_change, 2e-10, 1e-21);
}

// The literal E18 capacity (fluid.pore_capacity = "porosity"): V_p = phi V_r, so an
// opening dV_r adds phi dV_r of capacity, a saturated domain's pressure falls by
// (K_f phi + P) dV_r / V_r (E17 with the capacity change phi dV_r), and the saturation of a
// dry one is V_f / (phi V_r); a cavity keeps its true cavity.
TEST(DomainInventory, PorosityCapacityFollowsPhiTimesTheApparentVolume) {
    InventoryParameters p = params();
    p.pore_capacity = PoreCapacity::porosity;
    DomainInventory inv;
    const std::vector<double> vr = {vr0, vr0};
    inv.initialise(vr, p, kf);
    EXPECT_EQ(inv.porosity_capacity, phi);
    inv.make_open_cavity(1, 0.5 * vr0, p);
    InventoryCounters events;
    // Dry: opened by 1 %, V_p = phi V_r and S = V_f / (phi V_r).
    inv.update_apparent_volume(0, 1.01 * vr0, events);
    EXPECT_NEAR(inv.pore_volume(0), phi * 1.01 * vr0, 1e-22);
    EXPECT_NEAR(inv.saturation(0), s0 / 1.01, 1e-12);
    // Saturated at 10 MPa, opened by dV = 1e-4 V_r: P falls by K_f phi dV / V_r.
    inv.fill_to_pressure(0, 10e6);
    const double v = inv.apparent_volume[0], dv = 1e-4 * v;
    inv.update_apparent_volume(0, v + dv, events);
    const double expected = kf * (inv.fluid_volume[0] - phi * (v + dv)) / (v + dv);
    EXPECT_NEAR(inv.pressure[0], expected, 1e-6);
    // To first order (K_f phi + P) dV / V: the capacity term and that of V_r in the
    // denominator; the skeleton rule's (K_f + P) dV / V is 143 times larger here.
    const double fall = (kf * phi + 10e6) * dv / v;
    EXPECT_NEAR(10e6 - inv.pressure[0], fall, 1e-3 * fall);
    EXPECT_LT(10e6 - inv.pressure[0], (kf + 10e6) * dv / v / 100.0);
    // The cavity: V_s stays the ring's part, V_p grows one for one.
    inv.update_apparent_volume(1, 1.01 * vr0, events);
    EXPECT_NEAR(inv.pore_volume(1), 0.51 * vr0, 1e-20);
}

TEST(DomainInventory, FloorResetsSolidVolumeAndCounts) {
    // eps = 0.05: the floor is V_p = 0.05 phi V_r0 = 1e-10, below V_f0 = S_0 phi V_r0 = 2e-10.
    DomainInventory inv = one_domain(0.05);
    const double vs0 = inv.solid_volume[0];
    // Compress by 0.99 phi V_r0: V_r - V_s = 0.01 phi V_r0 < 0.05 phi V_r0 -> floor.
    const double vr = vr0 - 0.99 * phi * vr0;
    inv.update_apparent_volumes(std::vector<double>{vr});
    EXPECT_NEAR(inv.pore_volume(0), 0.05 * phi * vr0, 1e-21);
    EXPECT_NEAR(inv.solid_volume[0], vr - 0.05 * phi * vr0, 1e-21);
    EXPECT_LT(inv.solid_volume[0], vs0);
    EXPECT_EQ(inv.counters.floor_hits, 1);
    EXPECT_EQ(inv.counters.floor_domains, 1);
    EXPECT_EQ(inv.hit_floor[0], 1);
    // The fluid did not move, but the capacity fell below it: saturated without inflow,
    // P = K_f (V_f - V_p) / V_r = 2e9 * 1e-10 / vr.
    EXPECT_EQ(inv.counters.saturated_without_inflow, 1);
    EXPECT_EQ(inv.saturated_dry[0], 1);
    EXPECT_NEAR(inv.pressure[0], kf * 1e-10 / vr, 1e-2);
    // The floor added capacity: from 0.01 to 0.05 phi V_r0.
    EXPECT_NEAR(inv.counters.floor_capacity, 0.04 * phi * vr0, 1e-21);
    // A further compression hits it again: a second event, still one domain.
    inv.update_apparent_volumes(std::vector<double>{vr - 1e-11});
    EXPECT_EQ(inv.counters.floor_hits, 2);
    EXPECT_EQ(inv.counters.floor_domains, 1);
    EXPECT_NEAR(inv.pore_volume(0), 0.05 * phi * vr0, 1e-21);
    EXPECT_EQ(inv.counters.saturated_without_inflow, 1); // it was saturated already
}

TEST(DomainInventory, SaturatesWithoutInflowAboveTheFloor) {
    DomainInventory inv = one_domain();
    inv.fluid_volume[0] = 0.9 * inv.pore_volume(0); // S = 0.9
    inv.refresh_pressures();
    // Compress by 0.2 phi V_r0: V_p = 0.8 phi V_r0 < V_f = 0.9 phi V_r0; no floor (0.1).
    inv.update_apparent_volumes(std::vector<double>{vr0 - 0.2 * phi * vr0});
    EXPECT_EQ(inv.counters.floor_hits, 0);
    EXPECT_EQ(inv.counters.saturated_without_inflow, 1);
    EXPECT_TRUE(inv.saturated(0));
    EXPECT_NEAR(inv.pressure[0], kf * 0.1 * phi * vr0 / (vr0 - 0.2 * phi * vr0), 1e-3);
}

TEST(DomainInventory, OpenCavityStartsFullAtZeroPressure) {
    DomainInventory inv;
    inv.initialise(std::vector<double>{vr0, 3e-4}, params(), kf);
    const double ring_part = 1e-4; // ring particles inside the borehole polygon
    inv.make_open_cavity(1, ring_part, params());
    EXPECT_EQ(inv.kind[1], DomainKind::cavity);
    EXPECT_DOUBLE_EQ(inv.pore_volume(1), 2e-4);
    EXPECT_DOUBLE_EQ(inv.fluid_volume[1], 2e-4);
    EXPECT_TRUE(inv.saturated(1));
    EXPECT_EQ(inv.pressure[1], 0.0);
    EXPECT_DOUBLE_EQ(inv.floor_volume[1], 0.1 * 2e-4);
    EXPECT_THROW(inv.make_open_cavity(1, 3e-4, params()), std::invalid_argument);
}

TEST(DomainInventory, StoredVolumeSumsFluid) {
    DomainInventory inv;
    inv.initialise(std::vector<double>{1e-6, 2e-6, 3e-6}, params(), kf);
    // S_0 phi (1 + 2 + 3) e-6 = 0.1 * 0.002 * 6e-6 = 1.2e-9.
    EXPECT_NEAR(inv.stored_volume(), 1.2e-9, 1e-21);
}

TEST(DomainInventory, RejectsBadVolumesAndParameters) {
    DomainInventory inv;
    EXPECT_THROW(inv.initialise(std::vector<double>{1e-6, 0.0}, params(), kf), SimulationError);
    InventoryParameters bad = params();
    bad.porosity = 0.0;
    EXPECT_THROW(inv.initialise(std::vector<double>{1e-6}, bad, kf), std::invalid_argument);
    inv.initialise(std::vector<double>{1e-6}, params(), kf);
    EXPECT_THROW(inv.update_apparent_volumes(std::vector<double>{-1e-7}), SimulationError);
    EXPECT_THROW(inv.update_apparent_volumes(std::vector<double>{1e-6, 1e-6}),
                 std::invalid_argument);
}

// The update over many domains (above the one-thread threshold, several blocks): the
// same counters and states, bit for bit, on one and on two threads, and the counters
// are the sums of what each domain did. A bad volume deep in the list is reported
// after the parallel pass, by its index.
TEST(DomainInventory, ManyDomainsGiveTheSameCountersOnAnyThreadCount) {
    constexpr std::size_t n = 10'000;
    std::vector<double> vr(n), squeezed(n);
    for (std::size_t d = 0; d < n; ++d) {
        vr[d] = vr0 * (1.0 + 1e-3 * static_cast<double>(d % 97));
        // Every 7th domain shrinks past its floor, the others shrink or grow a little.
        const double pore0 = phi * vr[d];
        squeezed[d] = d % 7 == 0 ? vr[d] - pore0 : vr[d] * (1.0 + 1e-6 * (double(d % 13) - 6.0));
    }
    const auto run = [&](int threads) {
        DomainInventory inv;
        inv.initialise(vr, params(), kf);
        const int saved = omp_get_max_threads();
        omp_set_num_threads(threads);
        inv.update_apparent_volumes(squeezed);
        inv.update_apparent_volumes(vr);
        omp_set_num_threads(saved);
        return inv;
    };
    const DomainInventory one = run(1), two = run(2);
    const std::int64_t squeezed_count = (n + 6) / 7;
    EXPECT_EQ(one.counters.floor_hits, squeezed_count);
    EXPECT_EQ(one.counters.floor_domains, squeezed_count);
    EXPECT_EQ(two.counters.floor_hits, one.counters.floor_hits);
    EXPECT_EQ(two.counters.floor_domains, one.counters.floor_domains);
    EXPECT_EQ(two.counters.saturated_without_inflow, one.counters.saturated_without_inflow);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(two.counters.capacity_change),
              std::bit_cast<std::uint64_t>(one.counters.capacity_change));
    EXPECT_EQ(std::bit_cast<std::uint64_t>(two.counters.floor_capacity),
              std::bit_cast<std::uint64_t>(one.counters.floor_capacity));
    // Each squeezed domain lost (1 - eps) phi V_r0 of capacity to the floor's reset.
    double expected_floor_capacity = 0.0;
    for (std::size_t d = 0; d < n; d += 7)
        expected_floor_capacity += 0.1 * phi * vr[d];
    EXPECT_NEAR(one.counters.floor_capacity, expected_floor_capacity,
                1e-9 * expected_floor_capacity);
    EXPECT_EQ(two.solid_volume, one.solid_volume);
    EXPECT_EQ(two.pressure, one.pressure);

    DomainInventory inv;
    inv.initialise(vr, params(), kf);
    std::vector<double> bad = vr;
    bad[8'765] = 0.0;
    try {
        inv.update_apparent_volumes(bad);
        ADD_FAILURE() << "no error for a zero volume";
    } catch (const SimulationError& e) {
        EXPECT_NE(std::string(e.what()).find("8765"), std::string::npos) << e.what();
    }
}
