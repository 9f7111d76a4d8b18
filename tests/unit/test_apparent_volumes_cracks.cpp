// The lazy apparent volumes (fluid/apparent_volumes.hpp) through topology changes and a
// checkpoint: on the lattice of tests/support/lazy_volume_lattice.hpp a crack is cut from
// the wetted left side towards the middle and wedged open step by step, so that its
// broken bonds stop adjoining one after another (a topology change at each: the network
// is rebuilt, the inventory transferred, the lazy bookkeeping reset) and the wet region
// grows along it. The lazy stage (one and two threads) must be the every-step update bit
// for bit throughout, and a stage restored mid-run from the checkpoint's bytes (the
// state codec) must go on exactly as the uninterrupted run.

#include "../support/lattice_crack.hpp"

#include <cstdint>
#include <cstdio>
#include <gtest/gtest.h>
#include <memory>
#include <string>
#include <vector>

using namespace hfdem;
using namespace hfdem::test;

namespace {

constexpr int steps = 400;

std::int64_t saturated_count(const DomainInventory& inv) {
    std::int64_t n = 0;
    for (std::size_t d = 0; d < inv.size(); ++d)
        n += inv.saturated(d) ? 1 : 0;
    return n;
}

} // namespace

TEST(ApparentVolumesCracks, LazyIsTheEveryStepUpdateBitForBitAsACrackOpensAndResumes) {
    Lattice lattice = triangular_lattice();
    Stage every(lattice, crack_parameters(VolumeUpdate::every_step), 1);
    Stage lazy(lattice, crack_parameters(VolumeUpdate::lazy), 1);
    Stage lazy_two(lattice, crack_parameters(VolumeUpdate::lazy, 1), 2);
    const std::vector<std::int32_t> broken = crack_bonds(lattice.bonds);
    ASSERT_GE(broken.size(), 2u * crack_columns - 2);
    // The checkpoint: mid-run, with the crack opening (topology changes before and after).
    constexpr int checkpoint_step = 220;
    std::unique_ptr<Stage> resumed;
    std::uint64_t seed = 2024;
    std::int64_t saturated_at_cut = 0, behind_steps = 0, changes_at_checkpoint = 0;
    std::int64_t updates_before = 0;
    for (int k = 0; k < steps; ++k) {
        if (k == cut_step) {
            for (Stage* s : {&every, &lazy, &lazy_two})
                cut(*s, broken);
            saturated_at_cut = saturated_count(every.fluid.inventory());
        }
        move_with_wedge(lattice.particles, k, seed);
        every.step(lattice.particles);
        lazy.step(lattice.particles);
        lazy_two.step(lattice.particles);
        if (resumed)
            resumed->step(lattice.particles);
        const std::string where = "step " + std::to_string(k);
        // A step that left domains behind: fewer updates than domains.
        const std::int64_t updates = lazy.fluid.statistics().volumes.domain_updates;
        const auto domains =
            static_cast<std::int64_t>(lazy.fluid.inventory_unsynchronised().size());
        behind_steps += updates - updates_before < domains ? 1 : 0;
        updates_before = updates;
        expect_same_exact_fields(lazy.fluid.inventory_unsynchronised(),
                                 every.fluid.inventory_unsynchronised(), where);
        expect_same_exact_fields(lazy_two.fluid.inventory_unsynchronised(),
                                 every.fluid.inventory_unsynchronised(), where + " (2 threads)");
        if (resumed)
            expect_same_exact_fields(resumed->fluid.inventory_unsynchronised(),
                                     every.fluid.inventory_unsynchronised(), where + " (resumed)");
        if (k % 9 == 4)
            expect_same_inventory(lazy_two.fluid, every.fluid, where + " (2 threads, read)");
        if (k == checkpoint_step) {
            // The lazy run's state (which brings its volumes up to date) through the codec;
            // the checkpointed run goes on as well.
            resumed = round_trip(lazy, lattice.particles, crack_parameters(VolumeUpdate::lazy), 1);
            changes_at_checkpoint = lazy.fluid.statistics().topology_changes;
            updates_before = lazy.fluid.statistics().volumes.domain_updates; // state() read
            // The restored inventory is the saved one (its network's areas are those of the
            // positions it was built at until the next step, as before the lazy volumes).
            const DomainInventory& restored = resumed->fluid.inventory();
            expect_same_exact_fields(restored, every.fluid.inventory(), where + " (restored)");
            for (std::size_t d = 0; d < restored.size(); ++d)
                ASSERT_EQ(bits(restored.apparent_volume[d]),
                          bits(every.fluid.inventory().apparent_volume[d]))
                    << where << " (restored) domain " << d;
        }
        ASSERT_FALSE(::testing::Test::HasFatalFailure());
    }
    ASSERT_TRUE(resumed);
    expect_same_inventory(lazy.fluid, every.fluid, "the end");
    expect_same_inventory(lazy_two.fluid, every.fluid, "the end (2 threads)");
    expect_same_inventory(resumed->fluid, every.fluid, "the end (resumed)");
    expect_same_inventory(resumed->fluid, lazy.fluid, "the end (resumed against lazy)");
    ASSERT_EQ(bits(resumed->fluid.time()), bits(lazy.fluid.time()));

    // What the run went through: topology changes on both sides of the checkpoint, the
    // front growing along the crack, domains left behind, and no missed event.
    const FluidStageStatistics& stats = lazy.fluid.statistics();
    const DomainInventory& inv = every.fluid.inventory();
    const std::int64_t saturated = saturated_count(inv);
    std::printf("{\"test\": \"apparent_volumes_cracks\", \"topology_changes\": %lld, "
                "\"at_checkpoint\": %lld, \"domains\": %zu, \"saturated_at_cut\": %lld, "
                "\"saturated\": %lld, \"lazy_updates_per_step\": %.1f, \"full_passes\": %lld, "
                "\"behind_steps\": %lld}\n",
                static_cast<long long>(stats.topology_changes),
                static_cast<long long>(changes_at_checkpoint), inv.size(),
                static_cast<long long>(saturated_at_cut), static_cast<long long>(saturated),
                static_cast<double>(stats.volumes.domain_updates) / steps,
                static_cast<long long>(stats.volumes.full_passes),
                static_cast<long long>(behind_steps));
    EXPECT_GE(changes_at_checkpoint, 2);
    EXPECT_GE(stats.topology_changes, changes_at_checkpoint + 2);
    EXPECT_EQ(resumed->fluid.statistics().topology_changes, stats.topology_changes);
    EXPECT_GT(saturated, saturated_at_cut);
    EXPECT_GT(behind_steps, steps / 2);
    EXPECT_EQ(stats.volumes.bound_misses, 0);
    EXPECT_EQ(lazy_two.fluid.statistics().volumes.bound_misses, 0);
    EXPECT_EQ(resumed->fluid.statistics().volumes.bound_misses, 0);
}
