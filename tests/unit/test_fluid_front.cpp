// The fluid front and the crack opening of the hydrofrac report (analysis/fluid_front.hpp):
// a 3 x 3 lattice of unit square domains, the centre one the source; hand-made records.

#include "analysis/fluid_front.hpp"

#include <gtest/gtest.h>
#include <vector>

using namespace hfdem;

namespace {

// 4 x 4 particles at unit spacing, joined along the lattice: 9 unit-square domains in a
// 3 x 3 specimen, the 8 outer ones with channels to the sides, the centre one interior.
struct Lattice {
    std::vector<Vec2> position;
    std::vector<double> radius;
    std::vector<ParticlePair> pairs;
    FlowNetwork network;
    DomainInventory inventory;
    Lattice() {
        for (int iy = 0; iy < 4; ++iy)
            for (int ix = 0; ix < 4; ++ix) {
                position.push_back({static_cast<double>(ix), static_cast<double>(iy)});
                radius.push_back(0.5);
            }
        const auto id = [](int ix, int iy) { return static_cast<std::int32_t>(4 * iy + ix); };
        for (int iy = 0; iy < 4; ++iy)
            for (int ix = 0; ix < 4; ++ix) {
                if (ix < 3)
                    pairs.emplace_back(id(ix, iy), id(ix + 1, iy));
                if (iy < 3)
                    pairs.emplace_back(id(ix, iy), id(ix, iy + 1));
            }
        network.rebuild({position, radius, pairs, {}, 3.0, 3.0});
        network.update_areas(position);
        std::vector<double> volume;
        for (const FlowDomain& d : network.domains())
            volume.push_back(d.area * 1.0); // t = 1 m
        InventoryParameters p;              // S_0 = 0.1: every domain unsaturated
        inventory.initialise(volume, p, 2e9);
    }
    std::int32_t domain_at(double x, double y) const { return network.locate({x, y}, position); }
    void saturate(double x, double y) { inventory.fill_to_pressure(domain_at(x, y), 0.0); }
};

} // namespace

TEST(SaturatedCluster, ReachesTheBoundaryOnlyThroughSaturatedNeighbours) {
    Lattice g;
    ASSERT_EQ(g.network.domain_count(), 9);
    const std::int32_t centre = g.domain_at(1.5, 1.5);
    ASSERT_GE(centre, 0);
    SaturatedCluster cluster;
    // Nothing saturated, not even the source.
    EXPECT_FALSE(cluster.reaches_boundary(g.network, g.inventory, centre));
    g.saturate(1.5, 1.5);
    // The centre square has no channel to a side.
    EXPECT_FALSE(cluster.reaches_boundary(g.network, g.inventory, centre));
    // A corner square touches the centre at a vertex only (no channel): not connected.
    g.saturate(0.5, 0.5);
    EXPECT_FALSE(cluster.reaches_boundary(g.network, g.inventory, centre));
    // The edge square right of the centre shares a channel with it and one with the
    // right side.
    g.saturate(2.5, 1.5);
    EXPECT_TRUE(cluster.reaches_boundary(g.network, g.inventory, centre));
    // A source that is not a domain, or unsaturated, reaches nothing.
    EXPECT_FALSE(cluster.reaches_boundary(g.network, g.inventory, -1));
    EXPECT_FALSE(cluster.reaches_boundary(g.network, g.inventory, g.domain_at(1.5, 0.5)));
    // A saturated source on the boundary reaches it by itself.
    EXPECT_TRUE(cluster.reaches_boundary(g.network, g.inventory, g.domain_at(0.5, 0.5)));
}

TEST(SaturatedArea, SumsTheSaturatedDomainsLeavingOutTheExcludedOne) {
    Lattice g;
    EXPECT_EQ(saturated_area(g.inventory, 1.0, -1), 0.0);
    g.saturate(1.5, 1.5);
    g.saturate(2.5, 1.5);
    // Two unit squares at t = 1 m; at t = 0.5 m the same V_r is twice the area.
    EXPECT_DOUBLE_EQ(saturated_area(g.inventory, 1.0, -1), 2.0);
    EXPECT_DOUBLE_EQ(saturated_area(g.inventory, 0.5, -1), 4.0);
    EXPECT_DOUBLE_EQ(saturated_area(g.inventory, 1.0, g.domain_at(1.5, 1.5)), 1.0);
}

TEST(CrackOpening, MeanOfTheGapOverBrokenPairsOnly) {
    Particles p;
    // Radii 1 mm; pair (0, 1) 0.1 mm apart, pair (1, 2) overlapping by 0.05 mm, pair
    // (2, 3) 0.3 mm apart.
    p.add({0.0, 0.0}, 1e-3, 2600.0, 1.0);
    p.add({2.1e-3, 0.0}, 1e-3, 2600.0, 1.0);
    p.add({4.05e-3, 0.0}, 1e-3, 2600.0, 1.0);
    p.add({6.35e-3, 0.0}, 1e-3, 2600.0, 1.0);
    Bonds bonds(3);
    bonds[0].i = 0, bonds[0].j = 1, bonds[0].intact = false;
    bonds[1].i = 1, bonds[1].j = 2, bonds[1].intact = false;
    bonds[2].i = 2, bonds[2].j = 3, bonds[2].intact = true; // intact: not a crack
    const CrackOpening o = crack_opening(p, bonds, nullptr);
    EXPECT_EQ(o.broken_pairs, 2u);
    // max(0, 0.1 mm) and max(0, -0.05 mm): mean 0.05 mm.
    EXPECT_NEAR(o.mean_opening, 0.05e-3, 1e-15);
    EXPECT_EQ(o.channels, 0u); // no fluid
    EXPECT_EQ(o.mean_channel_aperture, 0.0);
    for (Bond& b : bonds)
        b.intact = true;
    EXPECT_EQ(crack_opening(p, bonds, nullptr).broken_pairs, 0u);
    EXPECT_EQ(crack_opening(p, bonds, nullptr).mean_opening, 0.0);
}
