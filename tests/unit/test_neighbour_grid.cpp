// The cell-grid pair search against its O(N^2) oracle and hand cases.

#include "core/random.hpp"
#include "mechanics/neighbour_grid.hpp"

#include <cstdint>
#include <gtest/gtest.h>
#include <utility>
#include <vector>

using namespace hfdem;

namespace {
using Pairs = std::vector<std::pair<std::int32_t, std::int32_t>>;

struct Disks {
    std::vector<Vec2> position;
    std::vector<double> radius;
};

// `count` disks, radii uniform in [r_min, r_max], centres uniform in a box of side
// `side` with its corner at `corner` (overlaps allowed: the search is pure geometry).
Disks random_disks(int count, double r_min, double r_max, double side, Vec2 corner,
                   std::uint64_t seed) {
    Random rng(seed);
    Disks d;
    for (int k = 0; k < count; ++k) {
        d.position.push_back(corner + Vec2{rng.uniform(0.0, side), rng.uniform(0.0, side)});
        d.radius.push_back(rng.uniform(r_min, r_max));
    }
    return d;
}
} // namespace

TEST(NeighbourGrid, HandCase) {
    // Disks of radius 1 at x = 0, 2.5, 5.5, 10 on a line: gaps 0.5, 1.0, 2.5.
    const std::vector<Vec2> x{{0.0, 0.0}, {2.5, 0.0}, {5.5, 0.0}, {10.0, 0.0}};
    const std::vector<double> r{1.0, 1.0, 1.0, 1.0};
    NeighbourGrid grid;
    Pairs pairs;
    grid.find_pairs(x, r, 0.0, pairs);
    EXPECT_TRUE(pairs.empty()); // no gap below 0
    grid.find_pairs(x, r, 0.75, pairs);
    EXPECT_EQ(pairs, (Pairs{{0, 1}}));
    grid.find_pairs(x, r, 1.5, pairs); // gap 1.0 < 1.5, and 0-2 has gap 3.5
    EXPECT_EQ(pairs, (Pairs{{0, 1}, {1, 2}}));
    grid.find_pairs(x, r, 1.0, pairs); // strictly below the skin: the gap of 1.0 is out
    EXPECT_EQ(pairs, (Pairs{{0, 1}}));
    grid.find_pairs(x, r, 3.6, pairs); // 0-2 gap 3.5 in, 1-3 gap 5.5 out, 2-3 gap 2.5 in
    EXPECT_EQ(pairs, (Pairs{{0, 1}, {0, 2}, {1, 2}, {2, 3}}));
}

TEST(NeighbourGrid, MatchesBruteForceOnRandomDisks) {
    NeighbourGrid grid; // reused across calls, as the engine does
    Pairs pairs;
    int compared = 0;
    for (std::uint64_t seed : {1u, 2u, 3u}) {
        // 400 disks, r in [0.5, 2.5] mm, in a 60 mm box away from the origin.
        const Disks d = random_disks(400, 0.5e-3, 2.5e-3, 60e-3, {-0.1, 0.37}, seed);
        for (double skin : {0.0, 1e-9, 0.25e-3, 1e-3, 5e-3}) {
            grid.find_pairs(d.position, d.radius, skin, pairs);
            const Pairs expected = brute_force_pairs(d.position, d.radius, skin);
            EXPECT_EQ(pairs, expected) << "seed " << seed << " skin " << skin;
            EXPECT_FALSE(expected.empty());
            ++compared;
        }
    }
    EXPECT_EQ(compared, 15);
}

TEST(NeighbourGrid, DegenerateLayouts) {
    NeighbourGrid grid;
    Pairs pairs;
    // None and one particle.
    grid.find_pairs({}, {}, 1.0, pairs);
    EXPECT_TRUE(pairs.empty());
    grid.find_pairs({{1.0, 1.0}}, {1.0}, 1.0, pairs);
    EXPECT_TRUE(pairs.empty());
    // All at one point: every pair.
    const std::vector<Vec2> same(5, Vec2{3.0, -2.0});
    const std::vector<double> r(5, 1e-3);
    grid.find_pairs(same, r, 0.0, pairs);
    EXPECT_EQ(pairs.size(), 10u);
    EXPECT_EQ(pairs, brute_force_pairs(same, r, 0.0));
    // A long thin row (one cell high) and a column, mixed radii.
    Random rng(11);
    std::vector<Vec2> row, column;
    std::vector<double> radii;
    for (int k = 0; k < 200; ++k) {
        const double s = rng.uniform(0.0, 0.5);
        row.push_back({s, 1e-3 * rng.uniform()});
        column.push_back({-1e-3 * rng.uniform(), -s});
        radii.push_back(rng.uniform(0.5e-3, 2.5e-3));
    }
    for (double skin : {0.0, 0.5e-3}) {
        grid.find_pairs(row, radii, skin, pairs);
        EXPECT_EQ(pairs, brute_force_pairs(row, radii, skin));
        grid.find_pairs(column, radii, skin, pairs);
        EXPECT_EQ(pairs, brute_force_pairs(column, radii, skin));
    }
    // One big disk among small ones: the cell is sized by the largest radius.
    Disks d = random_disks(300, 0.1e-3, 0.3e-3, 20e-3, {0.0, 0.0}, 5);
    d.position.push_back({10e-3, 10e-3});
    d.radius.push_back(5e-3);
    grid.find_pairs(d.position, d.radius, 0.1e-3, pairs);
    EXPECT_EQ(pairs, brute_force_pairs(d.position, d.radius, 0.1e-3));
}
