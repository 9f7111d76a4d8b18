// The lazy apparent volumes of the fluid stage (fluid/apparent_volumes.hpp) against the
// update of every domain every step (VolumeUpdate::every_step), on a bonded triangular
// lattice of 4,600 domains (three update blocks) whose left side is held at a pressure,
// so that a wet front advances, while the lattice is strained (the bound's groups are
// triggered and full passes follow), every particle jitters, and one particle is pushed
// into the triangles ahead of it until they saturate without inflow and hit the floor.
// Every step the exact fields of the lazy inventory are compared bit for bit; a second
// lazy run on two threads is brought up to date every few steps and compared in full.

#include "../support/lazy_volume_lattice.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <gtest/gtest.h>
#include <omp.h>
#include <string>
#include <vector>

using namespace hfdem;
using namespace hfdem::test;

namespace {

constexpr int steps = 400;

// The capacity change counter telescopes exactly: it is the sum over the domains of
// their quantised V_p now less that at the start (no topology change in between).
double telescoped_capacity_change(const DomainInventory& now, const std::vector<double>& start) {
    double sum = 0.0;
    for (std::size_t d = 0; d < now.size(); ++d)
        sum += quantised_capacity(now.pore_volume(d), now.capacity_quantum) -
               quantised_capacity(start[d], now.capacity_quantum);
    return sum;
}

struct Outcome {
    InventoryCounters counters;
    ApparentVolumeStatistics lazy_volumes;
    std::int64_t saturated = 0;
    std::size_t domains = 0;
};

Outcome run_and_compare(double initial_saturation) {
    Lattice lattice = triangular_lattice();
    Stage every(lattice, parameters(initial_saturation, VolumeUpdate::every_step), 1);
    Stage lazy(lattice, parameters(initial_saturation, VolumeUpdate::lazy), 1);
    FluidParameters two_threads = parameters(initial_saturation, VolumeUpdate::lazy);
    two_threads.parallel_min_items = 1; // every loop that can split does
    Stage lazy_read(lattice, two_threads, 2);
    std::vector<double> pore_at_start;
    for (std::size_t d = 0; d < every.fluid.inventory().size(); ++d)
        pore_at_start.push_back(every.fluid.inventory().pore_volume(d));
    std::uint64_t seed = 12345;
    Outcome out;
    for (int k = 0; k < steps; ++k) {
        move(lattice.particles, k, seed);
        every.step(lattice.particles);
        lazy.step(lattice.particles);
        lazy_read.step(lattice.particles);
        const std::string where = "step " + std::to_string(k);
        expect_same_exact_fields(lazy.fluid.inventory_unsynchronised(),
                                 every.fluid.inventory_unsynchronised(), where);
        if (k % 7 == 3)
            expect_same_inventory(lazy_read.fluid, every.fluid, where + " (read)");
        if (::testing::Test::HasFatalFailure())
            return out;
    }
    expect_same_inventory(lazy.fluid, every.fluid, "the end");
    expect_same_inventory(lazy_read.fluid, every.fluid, "the end (read)");
    const DomainInventory& inv = every.fluid.inventory();
    EXPECT_EQ(bits(inv.counters.capacity_change),
              bits(telescoped_capacity_change(inv, pore_at_start)));
    // Conservation: what came in is stored or left, to round-off.
    const FluidBalanceReport balance = lazy.fluid.balance_report();
    EXPECT_GT(balance.stored_change, 0.0);
    EXPECT_LT(balance.relative_error, 1e-12);
    out.counters = inv.counters;
    out.lazy_volumes = lazy.fluid.statistics().volumes;
    out.domains = inv.size();
    for (std::size_t d = 0; d < inv.size(); ++d)
        out.saturated += inv.saturated(d) ? 1 : 0;
    EXPECT_EQ(lazy_read.fluid.statistics().volumes.bound_misses, 0);
    std::printf("{\"test\": \"apparent_volumes\", \"initial_saturation\": %.2f, \"domains\": "
                "%zu, \"saturated\": %lld, \"saturated_without_inflow\": %lld, "
                "\"floor_domains\": %lld, \"floor_hits\": %lld, \"lazy_updates_per_step\": %.1f, "
                "\"full_passes\": %lld}\n",
                initial_saturation, out.domains, static_cast<long long>(out.saturated),
                static_cast<long long>(out.counters.saturated_without_inflow),
                static_cast<long long>(out.counters.floor_domains),
                static_cast<long long>(out.counters.floor_hits),
                static_cast<double>(out.lazy_volumes.domain_updates) / steps,
                static_cast<long long>(out.lazy_volumes.full_passes));
    return out;
}

} // namespace

// Saturation without inflow, then the floor (S_0 = 0.3 > eps = 0.1).
TEST(ApparentVolumes, LazyIsTheEveryStepUpdateBitForBitThroughSaturationAndTheFloor) {
    const Outcome out = run_and_compare(0.3);
    ASSERT_FALSE(::testing::Test::HasFatalFailure());
    EXPECT_GT(out.domains, 4096u); // three blocks: the parallel paths split
    EXPECT_GE(out.counters.saturated_without_inflow, 1);
    EXPECT_GE(out.counters.floor_domains, 1);
    EXPECT_GT(out.saturated, 100); // the front advanced from the left side
    // It was lazy: far fewer updates than every domain every step, the bound was reset
    // by full passes, and it never left a domain behind that had an event.
    const auto every_step_updates = static_cast<std::int64_t>(out.domains) * steps;
    EXPECT_LT(out.lazy_volumes.domain_updates, every_step_updates / 2);
    EXPECT_GE(out.lazy_volumes.full_passes, 3);
    EXPECT_LT(out.lazy_volumes.full_passes, steps / 4);
    EXPECT_EQ(out.lazy_volumes.bound_misses, 0);
}

// The floor without saturation (S_0 = 0.05 < eps: V_f stays below every capacity).
TEST(ApparentVolumes, LazyIsTheEveryStepUpdateBitForBitAtTheFloorOfADryDomain) {
    const Outcome out = run_and_compare(0.05);
    ASSERT_FALSE(::testing::Test::HasFatalFailure());
    EXPECT_GE(out.counters.floor_domains, 1);
    EXPECT_GE(out.counters.floor_hits, out.counters.floor_domains);
    EXPECT_EQ(out.lazy_volumes.bound_misses, 0);
}

// A reader bringing the volumes up to date (state(), inventory()) changes nothing of
// what follows, and the lazy run left domains behind (or the test would prove nothing).
TEST(ApparentVolumes, ReadingTheInventoryChangesNoResult) {
    Lattice lattice = triangular_lattice();
    Stage quiet(lattice, parameters(0.3, VolumeUpdate::lazy), 1);
    Stage read(lattice, parameters(0.3, VolumeUpdate::lazy), 1);
    std::uint64_t seed = 7;
    bool behind = false;
    for (int k = 0; k < 200; ++k) {
        move(lattice.particles, k, seed);
        quiet.step(lattice.particles);
        read.step(lattice.particles);
        const DomainInventory& unsynchronised = read.fluid.inventory_unsynchronised();
        const FlowNetwork& network = read.fluid.network_unsynchronised();
        for (std::size_t d = 0; d < unsynchronised.size() && !behind; ++d)
            behind =
                unsynchronised.apparent_volume[d] !=
                network.polygon_area(static_cast<std::int32_t>(d), lattice.particles.position) *
                    thickness;
        const FluidState state = read.fluid.state();
        ASSERT_EQ(state.inventory.size(), read.fluid.inventory().size());
    }
    EXPECT_TRUE(behind);
    expect_same_inventory(quiet.fluid, read.fluid, "after 200 steps");
}

namespace {

// The lattice domain of the triangle (ix, iy), (ix + 1, iy), (ix + 1, iy + 1), iy odd (its
// row shifted right, so these three are a triangle), and its corners.
struct Triangle {
    std::int32_t domain = -1;
    std::array<std::size_t, 3> corner{};
};
Triangle triangle(const FlowNetwork& network, const Particles& p, int ix, int iy) {
    Triangle t;
    t.corner = {static_cast<std::size_t>(iy * columns + ix),
                static_cast<std::size_t>(iy * columns + ix + 1),
                static_cast<std::size_t>((iy + 1) * columns + ix + 1)};
    const Vec2 centroid =
        (p.position[t.corner[0]] + p.position[t.corner[1]] + p.position[t.corner[2]]) / 3.0;
    t.domain = network.locate(centroid, p.position);
    return t;
}

// Moves the triangle's corners towards its centroid by `step` each: its area shrinks by
// about 2 A step / R, half the bound's t (delta L) (R the circumradius, L = 3 sqrt(3) R).
void shrink(Particles& p, const Triangle& t, double step) {
    const Vec2 centroid =
        (p.position[t.corner[0]] + p.position[t.corner[1]] + p.position[t.corner[2]]) / 3.0;
    for (const std::size_t q : t.corner) {
        const Vec2 towards = centroid - p.position[q];
        p.position[q] += (step / norm(towards)) * towards;
    }
}

} // namespace

// The bound on its own: two domains set 1 % of their capacity short of an event (one of
// saturating without inflow, one of the floor) are shrunk towards their centroids, with
// nothing else moving and no inflow. They must be updated before the event, while every
// other domain stays behind: one full pass (the first), a handful of updates per step,
// no miss, and the events themselves bit for bit as the every-step update has them.
TEST(ApparentVolumes, ADomainNearItsEventIsUpdatedBeforeIt) {
    Lattice lattice = triangular_lattice();
    Stage every(lattice, parameters(0.3, VolumeUpdate::every_step, 0.0), 1);
    Stage lazy(lattice, parameters(0.3, VolumeUpdate::lazy, 0.0), 1);
    const Triangle wet =
        triangle(every.fluid.network(), lattice.particles, columns / 2, rows / 2 + 1);
    const Triangle dry = triangle(every.fluid.network(), lattice.particles, 10, 11);
    ASSERT_GE(wet.domain, 0);
    ASSERT_GE(dry.domain, 0);
    for (Stage* s : {&every, &lazy}) {
        FluidState state = s->fluid.state();
        DomainInventory& inv = state.inventory;
        const auto w = static_cast<std::size_t>(wet.domain),
                   f = static_cast<std::size_t>(dry.domain);
        inv.fluid_volume[w] = 0.99 * inv.pore_volume(w); // 1 % short of saturating
        inv.fluid_volume[f] = 0.5 * inv.floor_volume[f];
        inv.solid_volume[f] = inv.apparent_volume[f] - 1.1 * inv.floor_volume[f]; // ~1 % of V_p
        inv.refresh_pressures();
        s->fluid.restore(s->fluid.parameters(), state, lattice.particles, s->bonds, s->contacts,
                         thickness);
    }
    const int run = 600;
    for (int k = 0; k < run; ++k) {
        shrink(lattice.particles, wet, 2e-11);
        shrink(lattice.particles, dry, 2e-11);
        every.step(lattice.particles);
        lazy.step(lattice.particles);
        expect_same_exact_fields(lazy.fluid.inventory_unsynchronised(),
                                 every.fluid.inventory_unsynchronised(),
                                 "step " + std::to_string(k));
        ASSERT_FALSE(::testing::Test::HasFatalFailure());
    }
    expect_same_inventory(lazy.fluid, every.fluid, "the end");
    const DomainInventory& inv = every.fluid.inventory();
    EXPECT_EQ(inv.saturated_dry[static_cast<std::size_t>(wet.domain)], 1);
    EXPECT_EQ(inv.hit_floor[static_cast<std::size_t>(dry.domain)], 1);
    const ApparentVolumeStatistics& v = lazy.fluid.statistics().volumes;
    EXPECT_EQ(v.full_passes, 1);
    EXPECT_EQ(v.bound_misses, 0);
    EXPECT_LT(v.domain_updates, 4 * static_cast<std::int64_t>(inv.size()));
}

// Fluid steps growing to seconds (the steady phases of the permeability test): the wet
// region grows by many domains within a step, and the solver reaches domains the step's
// update left behind (a slow strain keeps them behind); it asks for them first.
TEST(ApparentVolumes, DomainsTheFrontReachesWithinAStepAreBroughtUpToDateFirst) {
    Lattice lattice = triangular_lattice();
    Stage every(lattice, parameters(0.3, VolumeUpdate::every_step), 1);
    Stage lazy(lattice, parameters(0.3, VolumeUpdate::lazy), 1);
    const Vec2 centre{0.5 * lattice.width, 0.5 * lattice.height};
    double step_length = 1e-3;
    int most_switched = 0;
    for (int k = 0; k < 80; ++k) {
        for (Vec2& x : lattice.particles.position)
            x += 1e-9 * (x - centre);
        const int saved = omp_get_max_threads();
        omp_set_num_threads(1);
        every.fluid.step(lattice.particles, every.bonds, every.contacts, step_length);
        lazy.fluid.step(lattice.particles, lazy.bonds, lazy.contacts, step_length);
        omp_set_num_threads(saved);
        step_length *= 1.15;
        most_switched =
            std::max(most_switched, every.fluid.statistics().last_step.domains_switched);
        expect_same_exact_fields(lazy.fluid.inventory_unsynchronised(),
                                 every.fluid.inventory_unsynchronised(),
                                 "step " + std::to_string(k));
        ASSERT_FALSE(::testing::Test::HasFatalFailure());
    }
    expect_same_inventory(lazy.fluid, every.fluid, "the end");
    EXPECT_GT(most_switched, 20); // many domains filled within one step
    EXPECT_EQ(lazy.fluid.statistics().volumes.bound_misses, 0);
}
