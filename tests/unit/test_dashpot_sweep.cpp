// The pairwise-implicit dashpots (src/mechanics/dashpot_sweep.hpp): one pair's backward
// Euler update against its closed form, the conservation it promises, the no-tension
// floor of a contact, the wall version, and the colouring that lets the sweep run on
// several threads with one result.

#include "mechanics/dashpot_sweep.hpp"

#include <cmath>
#include <cstdint>
#include <gtest/gtest.h>
#include <set>
#include <vector>

using namespace hfdem;

namespace {

struct Pair {
    std::int32_t i;
    std::int32_t j;
};

// A pair 2 mm apart along a tilted normal, unequal masses and inertias.
struct PairState {
    Vec2 xi{0.0, 0.0}, xj{};
    Vec2 vi{0.3, -0.2}, vj{-0.1, 0.5};
    double wi = 40.0, wj = -25.0;
    double mi = 8.2e-3, mj = 3.1e-3, ji = 4.0e-9, jj = 1.1e-9;
    Vec2 n{};
    PairState() {
        n = Vec2{std::cos(0.4), std::sin(0.4)};
        xj = xi + 2.0e-3 * n;
    }
};

double linear(const PairState& s, int axis) {
    const Vec2 p = s.mi * s.vi + s.mj * s.vj;
    return axis == 0 ? p.x : p.y;
}
double angular(const PairState& s) {
    return s.mi * cross(s.xi, s.vi) + s.mj * cross(s.xj, s.vj) + s.ji * s.wi + s.jj * s.wj;
}

} // namespace

TEST(DashpotSweep, PairUpdateIsBackwardEulerOnTheRelativeVelocities) {
    PairState s;
    const double dt = 2.0e-8, cn = 3.0e3, cs = 2.2e3, lever = 1.0e-3;
    const ParticleGains gi{dt / s.mi, dt / s.ji}, gj{dt / s.mj, dt / s.jj};
    DashpotLink link{s.n, lever, lever, cn, cs};
    const Vec2 t = perp(s.n);
    const double un0 = dot(s.vj - s.vi, s.n);
    const double us0 = dot(s.vj - s.vi, t) - lever * (s.wi + s.wj);
    const double p0x = linear(s, 0), p0y = linear(s, 1), l0 = angular(s);
    const PairForce f = apply_pair_dashpots(link, gi, gj, s.vi, s.vj, s.wi, s.wj);
    const double an = dt / s.mi + dt / s.mj;
    const double as = an + lever * lever * (dt / s.ji + dt / s.jj);
    const double un = dot(s.vj - s.vi, s.n);
    const double us = dot(s.vj - s.vi, t) - lever * (s.wi + s.wj);
    EXPECT_NEAR(un, un0 / (1.0 + cn * an), 1e-12 * std::abs(un0));
    EXPECT_NEAR(us, us0 / (1.0 + cs * as), 1e-12 * std::abs(us0));
    // The returned forces are the dashpots' -C u+ in the conventions of E13.
    EXPECT_NEAR(dot(f.force_on_j, s.n), -cn * un, 1e-9 * cn * std::abs(un));
    EXPECT_NEAR(-dot(f.force_on_j, t), cs * us, 1e-9 * cs * std::abs(us));
    EXPECT_NEAR(f.moment_i, lever * cs * us, 1e-9 * std::abs(lever * cs * us));
    // Equal and opposite impulses at the contact point: momentum is unchanged.
    EXPECT_NEAR(linear(s, 0), p0x, 1e-15);
    EXPECT_NEAR(linear(s, 1), p0y, 1e-15);
    EXPECT_NEAR(angular(s), l0, 1e-15 * (std::abs(l0) + 1e-6));
}

TEST(DashpotSweep, DashpotsOnlyTakeKineticEnergyAtAnyStep) {
    // Backward Euler shrinks |u| by 1 / (1 + dt C a) however large dt C a: the kinetic
    // energy falls and the relative motion never reverses.
    for (const double dt : {1e-9, 1e-7, 1e-5, 1e-2}) {
        PairState s;
        const DashpotLink link{s.n, 1.0e-3, 0.9e-3, 3.0e3, 2.2e3};
        const auto kinetic = [&] {
            return 0.5 * (s.mi * norm_squared(s.vi) + s.mj * norm_squared(s.vj) +
                          s.ji * s.wi * s.wi + s.jj * s.wj * s.wj);
        };
        const double e0 = kinetic();
        const double un0 = dot(s.vj - s.vi, s.n);
        apply_pair_dashpots(link, {dt / s.mi, dt / s.ji}, {dt / s.mj, dt / s.jj}, s.vi, s.vj, s.wi,
                            s.wj);
        const double un = dot(s.vj - s.vi, s.n);
        EXPECT_LT(kinetic(), e0) << dt;
        EXPECT_GE(un * un0, 0.0) << dt;
        EXPECT_LE(std::abs(un), std::abs(un0)) << dt;
    }
}

TEST(DashpotSweep, ContactDashpotPullsNoHarderThanItsSpringPushes) {
    // A contact separating fast: the normal dashpot would pull (tension); the total
    // normal force spring + dashpot may not be negative, so the dashpot force stops at
    // -spring force.
    PairState s;
    s.vi = -1.0 * s.n;
    s.vj = 1.0 * s.n;
    const double spring = 5.0; // N
    const double dt = 1e-8;
    const DashpotLink link{s.n, 1.0e-3, 1.0e-3, 3.0e3, 0.0, -spring};
    const PairForce f = apply_pair_dashpots(link, {dt / s.mi, dt / s.ji}, {dt / s.mj, dt / s.jj},
                                            s.vi, s.vj, s.wi, s.wj);
    EXPECT_DOUBLE_EQ(dot(f.force_on_j, s.n), -spring);
    EXPECT_DOUBLE_EQ(f.moment_i, 0.0); // no shear dashpot given
}

TEST(DashpotSweep, WallDashpotsActOnTheVelocityRelativeToTheWall) {
    const Vec2 n{0.0, 1.0}; // from a bottom wall into the particle
    const Vec2 wall_velocity{0.0, 0.2};
    Vec2 v{0.5, -0.4};
    double w = 30.0;
    const double m = 5e-3, j = 2e-9, dt = 5e-8, l = 0.9e-3, cn = 2.0e3, cs = 1.5e3;
    const double un0 = dot(v - wall_velocity, n);
    const double us0 = dot(v - wall_velocity, perp(n)) - l * w;
    apply_wall_dashpots({n, 0.0, l, cn, cs}, {dt / m, dt / j}, wall_velocity, v, w);
    EXPECT_NEAR(dot(v - wall_velocity, n), un0 / (1.0 + cn * dt / m), 1e-12);
    EXPECT_NEAR(dot(v - wall_velocity, perp(n)) - l * w,
                us0 / (1.0 + cs * (dt / m + l * l * dt / j)), 1e-12);
}

namespace {

// Every pair once, in blocks of consecutive pairs; no two blocks of one colour share a
// particle; the blocks of a colour in list order.
void expect_valid_sweep(const SweepOrder& order, const std::vector<Pair>& pairs) {
    std::vector<std::int32_t> all(order.blocks.begin(), order.blocks.end());
    all.insert(all.end(), order.serial.begin(), order.serial.end());
    std::set<std::int32_t> seen;
    for (const std::int32_t b : all)
        for (std::int32_t q = order.block_begin(b); q < order.block_end(b); ++q) {
            const SweepOrder::Entry& e = order.order[static_cast<std::size_t>(q)];
            const std::int32_t k = e.pair;
            EXPECT_EQ(e.i, pairs[static_cast<std::size_t>(k)].i);
            EXPECT_EQ(e.j, pairs[static_cast<std::size_t>(k)].j);
            EXPECT_TRUE(seen.insert(k).second) << "pair " << k << " twice";
            EXPECT_GE(k, order.block_begin(b)) << "pair " << k << " outside block " << b;
            EXPECT_LT(k, order.block_end(b)) << "pair " << k << " outside block " << b;
        }
    EXPECT_EQ(seen.size(), pairs.size());
    for (std::size_t c = 0; c < order.colour_count(); ++c) {
        std::set<std::int32_t> touched_by_earlier_blocks;
        for (std::int32_t q = order.colour_offsets[c]; q < order.colour_offsets[c + 1]; ++q) {
            const std::int32_t b = order.blocks[static_cast<std::size_t>(q)];
            std::set<std::int32_t> touched;
            for (std::int32_t k = order.block_begin(b); k < order.block_end(b); ++k) {
                const Pair& p = pairs[static_cast<std::size_t>(k)];
                touched.insert(p.i);
                touched.insert(p.j);
            }
            for (const std::int32_t particle : touched)
                EXPECT_TRUE(touched_by_earlier_blocks.insert(particle).second)
                    << "colour " << c << ", block " << b << ", particle " << particle;
            if (q > order.colour_offsets[c]) {
                EXPECT_LT(order.blocks[static_cast<std::size_t>(q) - 1], b);
            }
        }
    }
}

std::vector<Pair> lattice_pairs(int nx, int ny) {
    std::vector<Pair> pairs;
    const auto id = [&](int x, int y) { return static_cast<std::int32_t>(y * nx + x); };
    for (int y = 0; y < ny; ++y)
        for (int x = 0; x < nx; ++x) {
            if (x + 1 < nx)
                pairs.push_back({id(x, y), id(x + 1, y)});
            if (y + 1 < ny)
                pairs.push_back({id(x, y), id(x, y + 1)});
            if (x + 1 < nx && y + 1 < ny)
                pairs.push_back({id(x, y), id(x + 1, y + 1)});
        }
    return pairs;
}

} // namespace

TEST(DashpotSweep, ColoursNeverShareAParticleAndCoverEveryPairOnce) {
    // Blocks of one pair (an edge colouring): a triangular lattice patch (degree 6) plus
    // a hub with 70 spokes, more than the 64 colours: the hub's last pairs go serial.
    const int nx = 12, ny = 10;
    std::vector<Pair> pairs = lattice_pairs(nx, ny);
    const std::size_t lattice_pair_count = pairs.size();
    const std::int32_t hub = nx * ny;
    for (std::int32_t k = 0; k < 70; ++k)
        pairs.push_back({hub, hub + 1 + k});
    const std::size_t particles = static_cast<std::size_t>(hub) + 71;
    SweepOrder order;
    order.build(particles, pairs, 1);
    EXPECT_EQ(order.serial.size(), 70u - SweepOrder::max_colours);
    expect_valid_sweep(order, pairs);
    // Greedy colouring needs at most 2 x degree - 1 colours for the lattice part.
    SweepOrder lattice;
    lattice.build(static_cast<std::size_t>(hub),
                  std::vector<Pair>(pairs.begin(), pairs.begin() + lattice_pair_count), 1);
    EXPECT_LE(lattice.colour_count(), 11u);
    EXPECT_TRUE(lattice.serial.empty());
}

TEST(DashpotSweep, BlocksOfConsecutivePairsColourALargeLatticeWithFewColours) {
    // 100 x 60 particles, 17,641 pairs listed by i: a block of 256 pairs spans about a
    // row and a half and meets the blocks a row before and after it, so a handful of
    // colours, each with enough blocks for the threads; a last, partial block.
    const int nx = 100, ny = 60;
    const std::vector<Pair> pairs = lattice_pairs(nx, ny);
    SweepOrder order;
    order.build(static_cast<std::size_t>(nx * ny), pairs);
    expect_valid_sweep(order, pairs);
    EXPECT_TRUE(order.serial.empty());
    EXPECT_LE(order.colour_count(), 6u);
    const std::size_t blocks = (pairs.size() + 255) / 256;
    EXPECT_EQ(order.blocks.size(), blocks);
    for (std::size_t c = 0; c < order.colour_count(); ++c)
        EXPECT_GE(order.colour_offsets[c + 1] - order.colour_offsets[c], 8) << "colour " << c;
    // Within a block, consecutive pairs share a particle only where one local colour ends
    // and the next begins: at most a dozen times per block (in list order, 2 of 3 do).
    std::size_t sharing = 0;
    for (std::size_t q = 1; q < order.order.size(); ++q) {
        const Pair& a = pairs[static_cast<std::size_t>(order.order[q - 1].pair)];
        const Pair& b = pairs[static_cast<std::size_t>(order.order[q].pair)];
        sharing += (a.i == b.i || a.i == b.j || a.j == b.i || a.j == b.j) ? 1 : 0;
    }
    EXPECT_LE(sharing, 12 * blocks);
}
