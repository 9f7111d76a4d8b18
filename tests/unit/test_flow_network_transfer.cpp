// The old -> new domain transfer: merges add, splits share by area, an opened
// domain hands its content to the outside, a domain closed off the outside starts
// empty, and random sequences of changes conserve the total to round-off.

#include "core/random.hpp"
#include "fluid/domain_transfer.hpp"
#include "fluid/flow_network.hpp"
#include "mechanics/neighbour_grid.hpp"
#include "packing/packing.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <gtest/gtest.h>
#include <numeric>
#include <utility>
#include <vector>

using namespace hfdem;

namespace {

using Pairs = std::vector<ParticlePair>;

std::size_t at(std::int32_t i) {
    return static_cast<std::size_t>(i);
}

struct Graph {
    std::vector<Vec2> position;
    std::vector<double> radius;
    double size = 10.0;
    std::int32_t add(Vec2 x) {
        position.push_back(x);
        radius.push_back(0.01);
        return static_cast<std::int32_t>(position.size()) - 1;
    }
    FlowNetwork build(const Pairs& pairs) const {
        FlowNetwork net;
        net.rebuild({position, radius, pairs, {}, size, size});
        return net;
    }
};

Pairs without(Pairs pairs, ParticlePair p) {
    pairs.erase(std::remove_if(pairs.begin(), pairs.end(),
                               [&](const ParticlePair& q) {
                                   return (q.first == p.first && q.second == p.second) ||
                                          (q.first == p.second && q.second == p.first);
                               }),
                pairs.end());
    return pairs;
}

// A square lattice of m x m unit cells with its lower-left node at (1, 1).
struct Lattice {
    Graph g;
    Pairs pairs;
    int m = 4;
    std::int32_t id(int x, int y) const { return y * (m + 1) + x; }
    Lattice() {
        for (int y = 0; y <= m; ++y)
            for (int x = 0; x <= m; ++x)
                g.add({1.0 + x, 1.0 + y});
        for (int y = 0; y <= m; ++y)
            for (int x = 0; x <= m; ++x) {
                if (x < m)
                    pairs.emplace_back(id(x, y), id(x + 1, y));
                if (y < m)
                    pairs.emplace_back(id(x, y), id(x, y + 1));
            }
    }
    // Centre of cell (x, y).
    static Vec2 cell(int x, int y) { return {1.5 + x, 1.5 + y}; }
};

std::vector<double> random_values(std::int32_t n, std::uint64_t seed) {
    Random rng(seed);
    std::vector<double> v(at(n));
    for (double& x : v)
        x = rng.uniform(0.5, 1.5);
    return v;
}

double sum(const std::vector<double>& v) {
    return std::accumulate(v.begin(), v.end(), 0.0);
}

} // namespace

TEST(FlowNetworkTransfer, UnchangedNetworkCopiesExactly) {
    const Lattice l;
    const FlowNetwork a = l.g.build(l.pairs);
    Pairs shuffled(l.pairs.rbegin(), l.pairs.rend()); // another order, same pairs
    for (auto& p : shuffled)
        std::swap(p.first, p.second);
    const FlowNetwork b = l.g.build(shuffled);
    DomainTransfer t;
    t.compute(a, b, l.g.position);
    ASSERT_EQ(t.group_count(), a.domain_count());
    const auto v = random_values(a.domain_count(), 1);
    std::vector<double> w(at(b.domain_count()), -1.0);
    EXPECT_EQ(t.apply(v, w), 0.0);
    for (std::int32_t d = 0; d < a.domain_count(); ++d) {
        const Vec2 p = Lattice::cell(d % 4, d / 4);
        const std::int32_t before = a.locate(p, l.g.position);
        const std::int32_t after = b.locate(p, l.g.position);
        EXPECT_TRUE(t.unchanged(t.old_group(before)));
        EXPECT_EQ(t.old_group(before), t.new_group(after));
        EXPECT_EQ(w[at(after)], v[at(before)]); // bit for bit
    }
}

TEST(FlowNetworkTransfer, MergeAddsAndOpeningDrains) {
    const Lattice l;
    const FlowNetwork a = l.g.build(l.pairs);
    const auto v = random_values(a.domain_count(), 2);
    const auto& x = l.g.position;
    // Remove the wall between cells (1, 1) and (2, 1): one domain holds both.
    {
        const FlowNetwork b = l.g.build(without(l.pairs, {l.id(2, 1), l.id(2, 2)}));
        ASSERT_EQ(b.domain_count(), a.domain_count() - 1);
        DomainTransfer t;
        t.compute(a, b, x);
        std::vector<double> w(at(b.domain_count()));
        EXPECT_EQ(t.apply(v, w), 0.0);
        const std::int32_t p = a.locate(Lattice::cell(1, 1), x);
        const std::int32_t q = a.locate(Lattice::cell(2, 1), x);
        const std::int32_t merged = b.locate(Lattice::cell(1, 1), x);
        EXPECT_EQ(b.locate(Lattice::cell(2, 1), x), merged);
        EXPECT_EQ(w[at(merged)], v[at(p)] + v[at(q)]);
        EXPECT_EQ(t.old_domains(t.new_group(merged)).size(), 2u);
        EXPECT_NEAR(sum(w), sum(v), 1e-15 * sum(v));
    }
    // Remove an outer wall of the corner cell (0, 0): it opens to the outside and its
    // content leaves; every other cell is copied.
    {
        const FlowNetwork b = l.g.build(without(l.pairs, {l.id(0, 0), l.id(1, 0)}));
        DomainTransfer t;
        t.compute(a, b, x);
        std::vector<double> w(at(b.domain_count()));
        const std::int32_t corner = a.locate(Lattice::cell(0, 0), x);
        EXPECT_TRUE(t.opened(t.old_group(corner)));
        // The first surviving channel of the cell that now borders the outside.
        const std::int32_t side = t.opened_side(t.old_group(corner));
        EXPECT_TRUE(side == boundary_code(WallSide::left) ||
                    side == boundary_code(WallSide::bottom));
        EXPECT_EQ(t.apply(v, w), v[at(corner)]);
        EXPECT_EQ(b.locate(Lattice::cell(0, 0), x), -1);
        EXPECT_NEAR(sum(w), sum(v) - v[at(corner)], 1e-15 * sum(v));
    }
}

TEST(FlowNetworkTransfer, ClosingOffTheOutsideStartsEmpty) {
    const Lattice l;
    const auto& x = l.g.position;
    const Pairs open = without(l.pairs, {l.id(3, 4), l.id(4, 4)});
    const FlowNetwork a = l.g.build(open);
    const FlowNetwork b = l.g.build(l.pairs);
    DomainTransfer t;
    t.compute(a, b, x);
    const auto v = random_values(a.domain_count(), 3);
    std::vector<double> w(at(b.domain_count()), -1.0);
    EXPECT_EQ(t.apply(v, w), 0.0);
    const std::int32_t closed = b.locate(Lattice::cell(3, 3), x);
    EXPECT_TRUE(t.unsourced(closed));
    EXPECT_EQ(w[at(closed)], 0.0);
    EXPECT_NEAR(sum(w), sum(v), 1e-15 * sum(v));
}

TEST(FlowNetworkTransfer, SplitSharesByArea) {
    // A regular hexagon cut by the chord 0-2 into a triangle and a pentagon, then by
    // the triangle 0-2-4, whose three channels are all new: four triangles.
    Graph g;
    std::vector<std::int32_t> rim;
    for (int k = 0; k < 6; ++k)
        rim.push_back(g.add({5.0 + 2.0 * std::cos(k * 1.0471975511965976),
                             5.0 + 2.0 * std::sin(k * 1.0471975511965976)}));
    Pairs hexagon;
    for (int k = 0; k < 6; ++k)
        hexagon.emplace_back(rim[at(k)], rim[at((k + 1) % 6)]);
    const FlowNetwork a = g.build(hexagon);
    ASSERT_EQ(a.domain_count(), 1);
    const double v = 3.0;
    const std::vector<double> old_values{v};
    {
        Pairs chord = hexagon;
        chord.emplace_back(rim[0], rim[2]);
        const FlowNetwork b = g.build(chord);
        ASSERT_EQ(b.domain_count(), 2);
        DomainTransfer t;
        t.compute(a, b, g.position);
        std::vector<double> w(2);
        EXPECT_EQ(t.apply(old_values, w), 0.0);
        // The triangle 0-1-2 is 1/6 of the hexagon's area.
        const std::int32_t tri = b.locate({5.0 + 1.2, 5.0 + 0.7}, g.position);
        ASSERT_GE(tri, 0);
        EXPECT_NEAR(w[at(tri)], v / 6.0, 1e-15);
        EXPECT_NEAR(w[at(1 - tri)], 5.0 * v / 6.0, 1e-15);
        EXPECT_DOUBLE_EQ(w[0] + w[1], v);
    }
    {
        Pairs star = hexagon;
        star.emplace_back(rim[0], rim[2]);
        star.emplace_back(rim[2], rim[4]);
        star.emplace_back(rim[4], rim[0]);
        const FlowNetwork b = g.build(star);
        ASSERT_EQ(b.domain_count(), 4);
        DomainTransfer t;
        t.compute(a, b, g.position);
        EXPECT_EQ(t.group_count(), 1);
        std::vector<double> w(4);
        t.apply(old_values, w);
        const std::int32_t middle = b.locate({5.0, 5.0}, g.position);
        EXPECT_NEAR(w[at(middle)], v / 2.0, 1e-15); // the inner triangle: half the hexagon
        for (std::int32_t d = 0; d < 4; ++d) {
            if (d != middle) {
                EXPECT_NEAR(w[at(d)], v / 6.0, 1e-15);
            }
        }
        EXPECT_NEAR(sum(w), v, 1e-15);
    }
}

TEST(FlowNetworkTransfer, DomainsMadeOfNewChannelsOnlyFindTheirSource) {
    // Three particles isolated inside a square become a triangle (all channels new),
    // and back (all channels gone).
    Graph g;
    const auto s0 = g.add({1.0, 1.0}), s1 = g.add({4.0, 1.0}), s2 = g.add({4.0, 4.0}),
               s3 = g.add({1.0, 4.0});
    const auto t0 = g.add({2.0, 2.0}), t1 = g.add({3.0, 2.0}), t2 = g.add({2.0, 3.0});
    const Pairs square{{s0, s1}, {s1, s2}, {s2, s3}, {s3, s0}};
    Pairs with_triangle = square;
    with_triangle.insert(with_triangle.end(), {{t0, t1}, {t1, t2}, {t2, t0}});
    const FlowNetwork a = g.build(square);
    const FlowNetwork b = g.build(with_triangle);
    ASSERT_EQ(b.domain_count(), 2);
    DomainTransfer forward;
    forward.compute(a, b, g.position);
    const std::vector<double> v{9.0};
    std::vector<double> w(2);
    EXPECT_EQ(forward.apply(v, w), 0.0);
    const std::int32_t tri = b.locate({2.2, 2.2}, g.position);
    EXPECT_FALSE(forward.unsourced(tri));
    EXPECT_NEAR(w[at(tri)], 9.0 * 0.5 / 9.0, 1e-15); // by area: 0.5 of 9
    EXPECT_NEAR(w[at(1 - tri)], 9.0 * 8.5 / 9.0, 1e-15);

    DomainTransfer back;
    back.compute(b, a, g.position);
    std::vector<double> u(1);
    EXPECT_EQ(back.apply(w, u), 0.0);
    EXPECT_EQ(u[0], w[0] + w[1]);
}

TEST(FlowNetworkTransfer, RandomChangesConserveTheTotal) {
    // A packed square; the universe of possible channels is every pair with a gap
    // below half of r_min (planar); 1 to 3 random pairs toggle per change.
    PackingParameters p;
    p.shape.width = p.shape.height = 0.015;
    p.radius_min = 0.5e-3;
    p.radius_max = 1.0e-3;
    p.seed = 5;
    const Packing pack = pack_specimen(p);
    NeighbourGrid grid;
    Pairs universe;
    grid.find_pairs(pack.centres, pack.radii, 0.5 * p.radius_min, universe);
    ASSERT_TRUE(find_crossing_channels(pack.centres, universe).empty());
    std::vector<char> on(universe.size());
    for (std::size_t k = 0; k < universe.size(); ++k) {
        const auto [i, j] = universe[k];
        on[k] = norm(pack.centres[at(j)] - pack.centres[at(i)]) - pack.radii[at(i)] -
                    pack.radii[at(j)] <
                p.contact_tolerance;
    }
    auto current = [&] {
        Pairs s;
        for (std::size_t k = 0; k < universe.size(); ++k)
            if (on[k])
                s.push_back(universe[k]);
        return s;
    };
    FlowNetworkInput input{pack.centres, pack.radii, {}, {}, 0.015, 0.015};
    Pairs pairs = current();
    input.adjoining = pairs;
    FlowNetwork before, after;
    before.rebuild(input);
    std::vector<double> v = random_values(before.domain_count(), 6), w;
    double total = sum(v);
    double drained = 0.0;
    DomainTransfer t;
    Random rng(7);
    int merges = 0, splits = 0;
    for (int change = 0; change < 250; ++change) {
        const int toggles = 1 + static_cast<int>(rng.uniform() * 3.0);
        for (int k = 0; k < toggles; ++k) {
            const auto e = static_cast<std::size_t>(rng.uniform() * static_cast<double>(on.size()));
            on[e] = !on[e];
        }
        pairs = current();
        input.adjoining = pairs;
        after.rebuild(input);
        t.compute(before, after, pack.centres);
        w.assign(at(after.domain_count()), -1.0);
        drained += t.apply(v, w);
        for (std::int32_t g = 0; g < t.group_count(); ++g) {
            const auto olds = t.old_domains(g);
            const auto news = t.new_domains(g);
            double pool = 0.0;
            for (const std::int32_t o : olds)
                pool += v[at(o)];
            if (t.unchanged(g)) {
                EXPECT_EQ(w[at(news[0])], v[at(olds[0])]);
            } else if (olds.size() == 2 && news.size() == 1 && !t.opened(g)) {
                EXPECT_EQ(w[at(news[0])], pool); // a merge adds
                ++merges;
            } else if (olds.size() == 1 && news.size() == 2 && !t.opened(g)) {
                // a split shares by area
                const double a0 = after.domains()[at(news[0])].area;
                const double a1 = after.domains()[at(news[1])].area;
                EXPECT_NEAR(w[at(news[0])] * a1, w[at(news[1])] * a0, 1e-12 * pool * (a0 + a1));
                ++splits;
            }
        }
        // A domain closed off the outside starts empty; refill it (injected).
        for (std::int32_t d = 0; d < after.domain_count(); ++d) {
            EXPECT_GE(w[at(d)], 0.0);
            if (t.unsourced(d)) {
                EXPECT_EQ(w[at(d)], 0.0);
                w[at(d)] = rng.uniform(0.5, 1.5);
                total += w[at(d)];
            }
        }
        ASSERT_NEAR(sum(w) + drained, total, 1e-12 * total) << "change " << change;
        std::swap(before, after);
        std::swap(v, w);
    }
    EXPECT_GT(merges, 10);
    EXPECT_GT(splits, 10);
}
