// The fluid front and the crack opening of the hydrofrac report (analysis/fluid_front.hpp):
// a 3 x 3 lattice of unit square domains, the centre one the source; hand-made records.

#include "../support/flow_lattice.hpp"
#include "analysis/fluid_front.hpp"

#include <gtest/gtest.h>

using namespace hfdem;

using Lattice = test::FlowLattice; // tests/support/flow_lattice.hpp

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
