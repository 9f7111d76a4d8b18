// The multi-rate flow (FluidParameters::flow_interval_steps, docs/fluid-coupling.md,
// "Multi-rate flow") on the lattice of tests/support/lazy_volume_lattice.hpp with the
// crack of tests/support/lattice_crack.hpp: a wet front from the pressurised left side,
// a strain and a particle pushed into the domains ahead of it (domains saturate without
// inflow and hit the floor), the crack cut and wedged open (topology changes). The flow
// runs every k steps, the storage law (E17/E18) every step: the balance closes to
// round-off, V_f moves only in flow steps while the pressures follow every step, 1 and 2
// threads give the same bits, a stage restored mid-interval goes on as the uninterrupted
// one, and on a still skeleton k steps of dt are one step of k dt bit for bit.

#include "../support/lattice_crack.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <gtest/gtest.h>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

using namespace hfdem;
using namespace hfdem::test;

namespace {

constexpr int steps = 400;

FluidParameters multirate(std::int64_t k, std::int64_t parallel_min_items = 1024) {
    FluidParameters p = crack_parameters(VolumeUpdate::lazy, parallel_min_items);
    p.flow_interval_steps = k;
    return p;
}

// As tests/validation/test_fluid_coupling_validation.cpp: every step may add a rounding of
// eps V_f to every V_f, so after N steps |residual| <= N eps sum V_f.
double round_off_floor(const FluidBalanceReport& balance, int step_count) {
    return step_count * std::numeric_limits<double>::epsilon() * balance.stored;
}

// The last step's fluid forces and moments of two stages, bit for bit.
void expect_same_forces(const FluidCoupling& a, const FluidCoupling& b, const std::string& where) {
    ASSERT_EQ(a.forced_particles().size(), b.forced_particles().size()) << where;
    for (std::size_t k = 0; k < a.forced_particles().size(); ++k) {
        const auto p = static_cast<std::size_t>(a.forced_particles()[k]);
        ASSERT_EQ(a.forced_particles()[k], b.forced_particles()[k]) << where;
        ASSERT_EQ(bits(a.fluid_force()[p].x), bits(b.fluid_force()[p].x)) << where << " " << p;
        ASSERT_EQ(bits(a.fluid_force()[p].y), bits(b.fluid_force()[p].y)) << where << " " << p;
        ASSERT_EQ(bits(a.fluid_moment()[p]), bits(b.fluid_moment()[p])) << where << " " << p;
    }
}

} // namespace

TEST(MultirateFlow, ConservesTheFluidToRoundOffEveryFourthAndSixteenthStep) {
    for (const std::int64_t k : {4, 16}) {
        Lattice lattice = triangular_lattice();
        Stage s(lattice, multirate(k), 1);
        const std::vector<std::int32_t> broken = crack_bonds(lattice.bonds);
        std::uint64_t seed = 2024;
        int held_steps = 0, held_pressure_changes = 0;
        for (int step = 0; step < steps; ++step) {
            if (step == cut_step)
                cut(s, broken);
            move_with_wedge(lattice.particles, step, seed);
            const double stored = s.fluid.inventory_unsynchronised().stored_volume();
            const std::vector<double> pressure = s.fluid.inventory_unsynchronised().pressure;
            const std::int64_t flows = s.fluid.statistics().flow_steps;
            s.step(lattice.particles);
            if (s.fluid.statistics().flow_steps != flows)
                continue;
            // Between flow steps no fluid moves (E14 is not evaluated), but the pressures
            // follow the pore volumes (E17/E18).
            ++held_steps;
            const DomainInventory& inv = s.fluid.inventory_unsynchronised();
            ASSERT_EQ(bits(inv.stored_volume()), bits(stored)) << "k " << k << " step " << step;
            ASSERT_EQ(inv.pressure.size(), pressure.size());
            for (std::size_t d = 0; d < pressure.size(); ++d)
                if (bits(inv.pressure[d]) != bits(pressure[d])) {
                    ++held_pressure_changes;
                    break;
                }
        }
        const FluidBalanceReport balance = s.fluid.balance_report();
        const FluidStageStatistics& stats = s.fluid.statistics();
        std::printf("{\"test\": \"multirate_balance\", \"k\": %lld, \"flow_steps\": %lld, "
                    "\"early_flow_steps\": %lld, \"topology_changes\": %lld, "
                    "\"held_steps_with_pressure_change\": %d, \"held_steps\": %d, "
                    "\"inflow\": %.6g, \"stored_change\": %.6g, \"residual\": %.3g, "
                    "\"floor\": %.3g, \"relative_error\": %.3g}\n",
                    static_cast<long long>(k), static_cast<long long>(stats.flow_steps),
                    static_cast<long long>(stats.early_flow_steps),
                    static_cast<long long>(stats.topology_changes), held_pressure_changes,
                    held_steps, -balance.total_outflow, balance.stored_change, balance.residual,
                    round_off_floor(balance, steps), balance.relative_error);
        EXPECT_LE(std::abs(balance.residual), round_off_floor(balance, steps)) << "k " << k;
        EXPECT_LT(balance.relative_error, 1e-10) << "k " << k;
        EXPECT_GT(balance.stored_change, 0.0); // the front came in from the left
        // Fewer flow steps than steps, more than one per interval: the topology changes
        // and the saturations by compression brought some forward.
        EXPECT_LT(stats.flow_steps, steps / 2);
        EXPECT_GT(stats.flow_steps, steps / k);
        EXPECT_GT(stats.early_flow_steps, 0);
        EXPECT_GE(stats.topology_changes, 2);
        EXPECT_GT(held_pressure_changes, held_steps / 2);
        EXPECT_EQ(stats.volumes.bound_misses, 0);
    }
}

TEST(MultirateFlow, OneAndTwoThreadsGiveTheSameBits) {
    Lattice lattice = triangular_lattice();
    Stage one(lattice, multirate(4, 1), 1);
    Stage two(lattice, multirate(4, 1), 2);
    const std::vector<std::int32_t> broken = crack_bonds(lattice.bonds);
    std::uint64_t seed = 2024;
    for (int step = 0; step < steps; ++step) {
        if (step == cut_step)
            for (Stage* s : {&one, &two})
                cut(*s, broken);
        move_with_wedge(lattice.particles, step, seed);
        one.step(lattice.particles);
        two.step(lattice.particles);
        const std::string where = "step " + std::to_string(step);
        expect_same_exact_fields(one.fluid.inventory_unsynchronised(),
                                 two.fluid.inventory_unsynchronised(), where);
        expect_same_forces(one.fluid, two.fluid, where);
        ASSERT_FALSE(::testing::Test::HasFatalFailure());
    }
    expect_same_inventory(one.fluid, two.fluid, "the end");
    EXPECT_EQ(one.fluid.statistics().flow_steps, two.fluid.statistics().flow_steps);
}

TEST(MultirateFlow, ResumesMidIntervalBitForBit) {
    Lattice lattice = triangular_lattice();
    const FluidParameters p = multirate(4);
    Stage run(lattice, p, 1);
    const std::vector<std::int32_t> broken = crack_bonds(lattice.bonds);
    std::unique_ptr<Stage> resumed;
    std::int64_t pending_at_checkpoint = 0;
    std::uint64_t seed = 2024;
    for (int step = 0; step < steps; ++step) {
        if (step == cut_step)
            cut(run, broken);
        move_with_wedge(lattice.particles, step, seed);
        run.step(lattice.particles);
        if (resumed) {
            resumed->step(lattice.particles);
            const std::string where = "step " + std::to_string(step);
            expect_same_exact_fields(resumed->fluid.inventory_unsynchronised(),
                                     run.fluid.inventory_unsynchronised(), where);
            expect_same_forces(resumed->fluid, run.fluid, where);
            ASSERT_FALSE(::testing::Test::HasFatalFailure());
        } else if (step >= 220 && run.fluid.state().flow_pending_steps > 0) {
            // Mid-interval, with the crack opening: the checkpoint's bytes.
            pending_at_checkpoint = run.fluid.state().flow_pending_steps;
            resumed = round_trip(run, lattice.particles, p, 1);
            expect_same_forces(resumed->fluid, run.fluid, "restored");
        }
    }
    ASSERT_TRUE(resumed);
    EXPECT_GT(pending_at_checkpoint, 0);
    expect_same_inventory(resumed->fluid, run.fluid, "the end");
    EXPECT_EQ(bits(resumed->fluid.time()), bits(run.fluid.time()));
    EXPECT_EQ(resumed->fluid.state().flow_pending_steps, run.fluid.state().flow_pending_steps);
    EXPECT_GE(run.fluid.statistics().topology_changes, 2);
}

// On a still skeleton nothing but the flow changes the inventory, so k steps of dt with
// the flow every k-th are one step of k dt (dt a power of two: the interval's summed
// length is exactly k dt), bit for bit.
TEST(MultirateFlow, OnAStillSkeletonKStepsAreOneStepOfKTimesTheLength) {
    const Lattice lattice = triangular_lattice();
    constexpr double short_step = 0x1p-15; // s, ~3e-5
    constexpr std::int64_t k = 8;
    Stage multi(lattice, multirate(k), 1);
    Stage single(lattice, multirate(1), 1);
    for (int n = 0; n < 12; ++n) {
        for (std::int64_t q = 0; q < k; ++q)
            multi.fluid.step(lattice.particles, multi.bonds, multi.contacts, short_step);
        single.fluid.step(lattice.particles, single.bonds, single.contacts,
                          static_cast<double>(k) * short_step);
        const std::string where = "interval " + std::to_string(n);
        expect_same_exact_fields(multi.fluid.inventory_unsynchronised(),
                                 single.fluid.inventory_unsynchronised(), where);
        expect_same_forces(multi.fluid, single.fluid, where);
        for (std::size_t side = 0; side < 4; ++side)
            ASSERT_EQ(bits(multi.fluid.side_inflow_rate()[side]),
                      bits(single.fluid.side_inflow_rate()[side]))
                << where;
        ASSERT_FALSE(::testing::Test::HasFatalFailure());
    }
    expect_same_inventory(multi.fluid, single.fluid, "the end");
    EXPECT_EQ(bits(multi.fluid.time()), bits(single.fluid.time()));
    EXPECT_EQ(multi.fluid.statistics().flow_steps, 12);
    EXPECT_GT(multi.fluid.balance_report().stored_change, 0.0);
}

TEST(MultirateFlow, NeedsAnIntervalOfAStepAndTheImplicitScheme) {
    const Lattice lattice = triangular_lattice();
    FluidParameters explicit_scheme = multirate(2);
    explicit_scheme.solver.scheme = FluidScheme::explicit_euler;
    FluidParameters none = multirate(0);
    for (const FluidParameters& p : {explicit_scheme, none}) {
        Bonds bonds = lattice.bonds;
        Contacts contacts = lattice.contacts;
        FluidCoupling fluid;
        EXPECT_THROW(fluid.start(p, lattice.particles, bonds, contacts, {}, lattice.width,
                                 lattice.height, thickness),
                     std::invalid_argument);
    }
}
