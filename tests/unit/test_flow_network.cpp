// The flow network's face walk on hand-made graphs: expected domains, areas,
// corners and channel sides derived by hand in each test.

#include "core/constants.hpp"
#include "core/error.hpp"
#include "fluid/corner_geometry.hpp"
#include "fluid/flow_network.hpp"
#include "mechanics/neighbour_grid.hpp"
#include "packing/packing.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <set>
#include <stdexcept>
#include <vector>

using namespace hfdem;

namespace {

using Pairs = std::vector<ParticlePair>;

struct Graph {
    std::vector<Vec2> position;
    std::vector<double> radius;
    Pairs pairs;
    std::vector<std::int32_t> ring;
    double width = 1.0;
    double height = 1.0;

    std::int32_t add(Vec2 x, double r = 0.01) {
        position.push_back(x);
        radius.push_back(r);
        return static_cast<std::int32_t>(position.size()) - 1;
    }
    void join(std::int32_t i, std::int32_t j) { pairs.emplace_back(i, j); }
    // A closed chain through the given particles.
    void loop(const std::vector<std::int32_t>& ids) {
        for (std::size_t k = 0; k < ids.size(); ++k)
            join(ids[k], ids[(k + 1) % ids.size()]);
    }
    FlowNetwork build() const {
        FlowNetwork net;
        net.rebuild({position, radius, pairs, ring, width, height});
        return net;
    }
};

// A square of side `a` with its lower-left corner at `corner`, counter-clockwise.
std::vector<std::int32_t> square(Graph& g, Vec2 corner, double a) {
    return {g.add(corner), g.add(corner + Vec2{a, 0.0}), g.add(corner + Vec2{a, a}),
            g.add(corner + Vec2{0.0, a})};
}

// Net E19 force per unit P r t on each particle: the sum over all its corners.
std::vector<Vec2> unit_pressure_force(const FlowNetwork& net, const std::vector<Vec2>& x) {
    std::vector<Vec2> f(x.size());
    for (std::int32_t d = 0; d < net.domain_count(); ++d)
        for (const FlowCorner& c : net.corners(d)) {
            const CornerDirections e = corner_directions(c, x);
            f[static_cast<std::size_t>(c.particle)] += arc_pressure_direction(e.e_a, e.e_b);
        }
    return f;
}

} // namespace

TEST(FlowNetwork, TriangleGivesOneCounterClockwiseDomain) {
    Graph g;
    g.width = g.height = 1.0;
    const auto a = g.add({0.2, 0.2}), b = g.add({0.6, 0.2}), c = g.add({0.2, 0.5});
    g.join(a, b); // left of a -> b is the inside: +s side is the domain
    g.join(c, b); // left of c -> b is the outside
    g.join(c, a);
    const FlowNetwork net = g.build();
    ASSERT_EQ(net.domain_count(), 1);
    EXPECT_NEAR(net.domains()[0].area, 0.5 * 0.4 * 0.3, 1e-16);
    const auto corners = net.corners(0);
    ASSERT_EQ(corners.size(), 3u);
    // Counter-clockwise a -> b -> c, the inside on the left.
    for (std::size_t k = 0; k < 3; ++k) {
        const FlowCorner& q = corners[k];
        const FlowCorner& r = corners[(k + 1) % 3];
        EXPECT_EQ(q.next, r.particle);
        EXPECT_EQ(r.prev, q.particle);
        EXPECT_GT(cross(g.position[static_cast<std::size_t>(q.next)] -
                            g.position[static_cast<std::size_t>(q.particle)],
                        g.position[static_cast<std::size_t>(r.next)] -
                            g.position[static_cast<std::size_t>(r.particle)]),
                  0.0);
    }
    const auto ch = net.channels();
    EXPECT_EQ(ch[0].plus_side, 0);
    EXPECT_EQ(ch[0].minus_side, boundary_code(WallSide::bottom)); // midpoint (0.4, 0.2)
    EXPECT_EQ(ch[1].minus_side, 0);
    EXPECT_EQ(ch[1].plus_side, boundary_code(WallSide::bottom)); // midpoint (0.4, 0.35)
    EXPECT_EQ(ch[2].plus_side, 0); // left of c -> a (downwards) is +x: the inside
    EXPECT_EQ(ch[2].minus_side, boundary_code(WallSide::left)); // midpoint (0.2, 0.35)
    EXPECT_EQ(net.statistics().boundary_channels, 3);
    EXPECT_EQ(net.exterior_cycles().size(), 1u);
    EXPECT_EQ(net.borehole_domain(), -1); // no ring given
}

TEST(FlowNetwork, NearestSide) {
    EXPECT_EQ(nearest_side({0.1, 0.5}, 2.0, 1.0), WallSide::left);
    EXPECT_EQ(nearest_side({1.95, 0.5}, 2.0, 1.0), WallSide::right);
    EXPECT_EQ(nearest_side({1.0, 0.05}, 2.0, 1.0), WallSide::bottom);
    EXPECT_EQ(nearest_side({1.0, 0.97}, 2.0, 1.0), WallSide::top);
    EXPECT_EQ(nearest_side({-0.1, 0.5}, 2.0, 1.0), WallSide::left); // outside counts too
    EXPECT_EQ(boundary_side(boundary_code(WallSide::top)), WallSide::top);
    EXPECT_FALSE(is_domain(boundary_code(WallSide::left)));
}

TEST(FlowNetwork, RingGivesExactlyOneInnerDomain) {
    // 24 disks of radius r on a circle of radius R around the specimen centre,
    // consecutive ones adjoining: one domain, the regular 24-gon, the borehole.
    Graph g;
    g.width = g.height = 0.2;
    const int n = 24;
    const double r = 1.5e-3;
    const double big_r = r / std::sin(pi / n);
    for (int k = 0; k < n; ++k) {
        const double t = 2.0 * pi * k / n + 0.1;
        g.ring.push_back(g.add({0.1 + big_r * std::cos(t), 0.1 + big_r * std::sin(t)}, r));
    }
    g.loop(g.ring);
    const FlowNetwork net = g.build();
    ASSERT_EQ(net.domain_count(), 1);
    EXPECT_NEAR(net.domains()[0].area, 0.5 * n * big_r * big_r * std::sin(2.0 * pi / n),
                1e-14 * big_r * big_r);
    EXPECT_EQ(net.borehole_domain(), 0);
    EXPECT_TRUE(net.borehole_intact());
    for (const FlowChannel& c : net.channels()) {
        EXPECT_EQ(c.plus_side, 0); // the ring runs counter-clockwise: inside on the left
        const Vec2 mid = 0.5 * (g.position[static_cast<std::size_t>(c.i)] +
                                g.position[static_cast<std::size_t>(c.j)]);
        EXPECT_EQ(c.minus_side, boundary_code(nearest_side(mid, 0.2, 0.2)));
    }
    // The ring's disks inside the polygon: each corner angle is pi - 2 pi / n.
    EXPECT_NEAR(domain_solid_area(net, 0, g.position, g.radius), 0.5 * r * r * (n - 2) * pi,
                1e-12 * r * r);
}

TEST(FlowNetwork, SquareLatticeDomainsAndAreas) {
    // (m + 1)^2 nodes of spacing a: m^2 square domains of area a^2.
    Graph g;
    const int m = 5;
    const double a = 0.1;
    for (int y = 0; y <= m; ++y)
        for (int x = 0; x <= m; ++x)
            g.add({0.2 + a * x, 0.2 + a * y});
    auto id = [&](int x, int y) { return y * (m + 1) + x; };
    for (int y = 0; y <= m; ++y)
        for (int x = 0; x <= m; ++x) {
            if (x < m)
                g.join(id(x, y), id(x + 1, y));
            if (y < m)
                g.join(id(x, y + 1), id(x, y)); // some pairs given "downwards"
        }
    FlowNetwork net = g.build();
    ASSERT_EQ(net.domain_count(), m * m);
    double total = 0.0;
    for (std::int32_t d = 0; d < net.domain_count(); ++d) {
        EXPECT_NEAR(net.domains()[static_cast<std::size_t>(d)].area, a * a, 1e-15);
        EXPECT_EQ(net.corners(d).size(), 4u);
        total += net.domains()[static_cast<std::size_t>(d)].area;
    }
    EXPECT_NEAR(total, (m * a) * (m * a), 1e-14);
    EXPECT_EQ(net.statistics().boundary_channels, 4 * m);
    // Each side of every channel: a domain inside, the nearest specimen side outside.
    for (const FlowChannel& c : net.channels()) {
        EXPECT_NE(c.plus_side, c.minus_side);
        const bool outer = !is_domain(c.plus_side) || !is_domain(c.minus_side);
        const Vec2 pi_ = g.position[static_cast<std::size_t>(c.i)];
        const Vec2 pj = g.position[static_cast<std::size_t>(c.j)];
        const bool on_hull = (pi_.x == pj.x && (pi_.x < 0.25 || pi_.x > 0.65)) ||
                             (pi_.y == pj.y && (pi_.y < 0.25 || pi_.y > 0.65));
        EXPECT_EQ(outer, on_hull);
    }
    // Uniform scaling by 1.01 about a point scales every area by 1.0201.
    std::vector<Vec2> moved = g.position;
    for (Vec2& x : moved)
        x = Vec2{0.5, 0.5} + 1.01 * (x - Vec2{0.5, 0.5});
    net.update_areas(moved);
    for (const FlowDomain& d : net.domains())
        EXPECT_NEAR(d.area, 1.0201 * a * a, 1e-15);
}

TEST(FlowNetwork, DanglingEdgesAndIsolatedParticles) {
    // A unit square with a dangling edge into it (0 -> 4) and one out of it (1 -> 5),
    // and an isolated particle 6 inside.
    Graph g;
    g.width = g.height = 4.0;
    const auto s = square(g, {1.0, 1.0}, 1.0);
    g.loop(s);
    const auto inner = g.add({1.5, 1.4});
    const auto outer = g.add({2.5, 0.5});
    g.add({1.2, 1.8});
    g.join(s[0], inner);
    g.join(outer, s[1]);
    const FlowNetwork net = g.build();
    ASSERT_EQ(net.domain_count(), 1);
    EXPECT_DOUBLE_EQ(net.domains()[0].area, 1.0);
    // The walk visits 0 twice (before and after the dangling edge) and 4 once.
    const auto corners = net.corners(0);
    EXPECT_EQ(corners.size(), 6u);
    EXPECT_EQ(std::count_if(corners.begin(), corners.end(),
                            [&](const FlowCorner& c) { return c.particle == s[0]; }),
              2);
    const auto tip = std::find_if(corners.begin(), corners.end(),
                                  [&](const FlowCorner& c) { return c.particle == inner; });
    ASSERT_NE(tip, corners.end());
    EXPECT_EQ(tip->next, tip->prev); // a full turn: no force
    const CornerDirections e = corner_directions(*tip, g.position);
    EXPECT_NEAR(arc_angle(e.e_a, e.e_b), 2.0 * pi, 1e-15);
    EXPECT_EQ(norm(arc_pressure_direction(e.e_a, e.e_b)), 0.0);
    const FlowChannel& into = net.channels()[4];
    EXPECT_EQ(into.plus_side, 0);
    EXPECT_EQ(into.minus_side, 0);
    const FlowChannel& out = net.channels()[5];
    EXPECT_EQ(out.plus_side, out.minus_side);
    EXPECT_FALSE(is_domain(out.plus_side));
    EXPECT_EQ(net.statistics().no_flow_channels, 2);
    EXPECT_EQ(net.statistics().isolated_particles, 1);
    EXPECT_EQ(net.statistics().components, 1);
    EXPECT_EQ(net.particle_corners(inner).size(), 1u);
    EXPECT_EQ(net.particle_corners(s[0]).size(), 3u); // twice inside, once outside
}

TEST(FlowNetwork, TwoComponentsSideBySide) {
    Graph g;
    g.width = g.height = 4.0;
    g.loop(square(g, {0.5, 0.5}, 1.0));
    g.loop(square(g, {2.0, 0.5}, 0.5));
    const FlowNetwork net = g.build();
    ASSERT_EQ(net.domain_count(), 2);
    EXPECT_EQ(net.statistics().components, 2);
    EXPECT_EQ(net.statistics().nested_components, 0);
    EXPECT_EQ(net.exterior_cycles().size(), 2u);
    std::vector<double> areas{net.domains()[0].area, net.domains()[1].area};
    std::sort(areas.begin(), areas.end());
    EXPECT_DOUBLE_EQ(areas[0], 0.25);
    EXPECT_DOUBLE_EQ(areas[1], 1.0);
    EXPECT_EQ(net.statistics().boundary_channels, 8);
    EXPECT_EQ(net.locate({1.0, 1.0}, g.position), net.channels()[0].plus_side);
    EXPECT_EQ(net.locate({1.75, 1.0}, g.position), -1); // between the two
}

TEST(FlowNetwork, FloatingComponentsAreHolesOfTheirDomain) {
    // Square A (side 3) holds square B (side 1.5) which holds triangle C; a tree T
    // (two channels) floats in A too. Domains: A minus B, B minus C, C.
    Graph g;
    g.width = g.height = 10.0;
    g.loop(square(g, {1.0, 1.0}, 3.0));
    g.loop(square(g, {1.5, 1.5}, 1.5));
    const auto c0 = g.add({1.8, 1.8}), c1 = g.add({2.4, 1.8}), c2 = g.add({1.8, 2.2});
    g.loop({c0, c1, c2});
    const auto t0 = g.add({3.3, 3.3}), t1 = g.add({3.6, 3.4}), t2 = g.add({3.5, 3.7});
    g.join(t0, t1);
    g.join(t1, t2);
    const FlowNetwork net = g.build();
    ASSERT_EQ(net.domain_count(), 3);
    EXPECT_EQ(net.statistics().components, 4);
    EXPECT_EQ(net.statistics().nested_components, 3);
    EXPECT_EQ(net.exterior_cycles().size(), 1u);
    const double tri = 0.5 * 0.6 * 0.4;
    const std::int32_t da = net.locate({1.2, 1.2}, g.position);
    const std::int32_t db = net.locate({1.6, 2.9}, g.position);
    const std::int32_t dc = net.locate({1.9, 1.9}, g.position);
    ASSERT_TRUE(da >= 0 && db >= 0 && dc >= 0);
    EXPECT_NE(da, db);
    EXPECT_NE(db, dc);
    EXPECT_NE(da, dc);
    EXPECT_NEAR(net.domains()[static_cast<std::size_t>(da)].area, 9.0 - 2.25, 1e-14);
    EXPECT_NEAR(net.domains()[static_cast<std::size_t>(db)].area, 2.25 - tri, 1e-14);
    EXPECT_NEAR(net.domains()[static_cast<std::size_t>(dc)].area, tri, 1e-14);
    EXPECT_EQ(net.cycles(da).size(), 3u); // its boundary, B's outer walk, the tree
    EXPECT_EQ(net.cycles(db).size(), 2u);
    EXPECT_EQ(net.cycles(dc).size(), 1u);
    EXPECT_EQ(net.locate({3.45, 3.45}, g.position), da); // beside the tree
    EXPECT_EQ(net.locate({0.5, 0.5}, g.position), -1);
    // Channels: B's walls separate A from B, C's walls B from C, the tree is inside A.
    for (const FlowChannel& c : net.channels()) {
        const std::set<std::int32_t> sides{c.plus_side, c.minus_side};
        if (c.i >= 4 && c.i < 8) {
            EXPECT_EQ(sides, (std::set<std::int32_t>{da, db}));
        } else if (c.i >= c0 && c.i <= c2) {
            EXPECT_EQ(sides, (std::set<std::int32_t>{db, dc}));
        } else if (c.i >= t0) {
            EXPECT_EQ(sides, (std::set<std::int32_t>{da}));
        }
    }
    // The components know their container.
    for (const FlowComponent& comp : net.components()) {
        const Vec2 p = g.position[static_cast<std::size_t>(comp.lowest_particle)];
        if (p.x == 1.0) {
            EXPECT_EQ(comp.container, -1);
        } else if (p.x == 1.5) {
            EXPECT_EQ(comp.container, da);
        } else if (p.x == 1.8) {
            EXPECT_EQ(comp.container, db);
        } else {
            EXPECT_EQ(comp.container, da);
        }
    }
}

TEST(FlowNetwork, FloatingComponentsOnTheRowOfAParticle) {
    // The ray west from C's smallest particle (2.5, 2) meets D's tip (1.8, 2)
    // exactly; D's own ray meets the diamond's wall. Both float in the diamond.
    Graph g;
    g.width = g.height = 4.0;
    g.loop({g.add({0.0, 2.0}), g.add({2.0, 0.0}), g.add({4.0, 2.0}), g.add({2.0, 4.0})});
    g.loop({g.add({1.8, 2.0}), g.add({1.0, 2.4}), g.add({1.0, 1.6})});
    g.loop({g.add({2.5, 2.0}), g.add({3.0, 1.8}), g.add({3.0, 2.3})});
    const FlowNetwork net = g.build();
    ASSERT_EQ(net.domain_count(), 3);
    EXPECT_EQ(net.statistics().nested_components, 2);
    const std::int32_t diamond = net.locate({0.5, 2.0}, g.position);
    ASSERT_GE(diamond, 0);
    EXPECT_NEAR(net.domains()[static_cast<std::size_t>(diamond)].area, 8.0 - 0.32 - 0.125, 1e-14);
    EXPECT_EQ(net.cycles(diamond).size(), 3u);
    for (const FlowComponent& comp : net.components())
        EXPECT_EQ(comp.container,
                  g.position[static_cast<std::size_t>(comp.lowest_particle)].x == 0.0 ? -1
                                                                                      : diamond);
}

TEST(FlowNetwork, UniformPressureOnAClosedRingOfDomains) {
    // A hexagon fan around particle 0: six triangular domains at the same pressure
    // push on 0 from all sides, net zero. An outer corner particle of a triangle of
    // angle 60 degrees gets 2 P r t sin(30 deg) = P r t along its outward bisector.
    Graph g;
    g.width = g.height = 4.0;
    const auto centre = g.add({2.0, 2.0});
    std::vector<std::int32_t> rim;
    for (int k = 0; k < 6; ++k)
        rim.push_back(g.add({2.0 + std::cos(pi * k / 3.0), 2.0 + std::sin(pi * k / 3.0)}));
    g.loop(rim);
    for (const auto v : rim)
        g.join(centre, v);
    const FlowNetwork net = g.build();
    ASSERT_EQ(net.domain_count(), 6);
    const std::vector<Vec2> f = unit_pressure_force(net, g.position);
    EXPECT_LT(norm(f[0]), 1e-15);
    // Rim particle k: two corners of 60 degrees, a 120-degree arc facing the centre;
    // the force 2 sin(60 deg) = sqrt(3) points outwards, away from the centre.
    for (int k = 0; k < 6; ++k) {
        const Vec2 out{std::cos(pi * k / 3.0), std::sin(pi * k / 3.0)};
        const Vec2 fk = f[static_cast<std::size_t>(rim[static_cast<std::size_t>(k)])];
        EXPECT_NEAR(fk.x, std::sqrt(3.0) * out.x, 1e-14);
        EXPECT_NEAR(fk.y, std::sqrt(3.0) * out.y, 1e-14);
    }
    // Every particle's corners (inside and outside) tile its full circle.
    for (std::int32_t v = 0; v < 7; ++v) {
        double turn = 0.0;
        for (const std::int32_t q : net.particle_corners(v)) {
            const CornerDirections e =
                corner_directions(net.corners()[static_cast<std::size_t>(q)], g.position);
            turn += arc_angle(e.e_a, e.e_b);
        }
        EXPECT_NEAR(turn, 2.0 * pi, 1e-14);
    }
}

TEST(FlowNetwork, BoreholeOfAPacking) {
    PackingParameters p;
    p.shape.width = p.shape.height = 0.02;
    p.shape.borehole_diameter = 4e-3;
    p.radius_min = 0.5e-3;
    p.radius_max = 1.0e-3;
    p.seed = 3;
    const Packing pack = pack_specimen(p);
    std::vector<std::int32_t> ring;
    for (std::size_t k = 0; k < pack.roles.size(); ++k)
        if (pack.roles[k] == PackingRole::borehole_ring)
            ring.push_back(static_cast<std::int32_t>(k));
    ASSERT_EQ(static_cast<int>(ring.size()), pack.borehole_ring_count);
    NeighbourGrid grid;
    Pairs pairs;
    grid.find_pairs(pack.centres, pack.radii, p.contact_tolerance, pairs);
    FlowNetwork net;
    net.rebuild({pack.centres, pack.radii, pairs, ring, 0.02, 0.02});
    ASSERT_GE(net.borehole_domain(), 0);
    EXPECT_TRUE(net.borehole_intact());
    // The ring polygon, its disks sorted by angle about the centre.
    std::vector<std::int32_t> sorted = ring;
    const Vec2 c{0.01, 0.01};
    std::sort(sorted.begin(), sorted.end(), [&](std::int32_t a, std::int32_t b) {
        const Vec2 u = pack.centres[static_cast<std::size_t>(a)] - c;
        const Vec2 v = pack.centres[static_cast<std::size_t>(b)] - c;
        return std::atan2(u.y, u.x) < std::atan2(v.y, v.x);
    });
    double twice = 0.0;
    for (std::size_t k = 0; k < sorted.size(); ++k)
        twice += cross(pack.centres[static_cast<std::size_t>(sorted[k])] - c,
                       pack.centres[static_cast<std::size_t>(sorted[(k + 1) % sorted.size()])] - c);
    const double ring_area = 0.5 * twice;
    const FlowDomain& hole = net.domains()[static_cast<std::size_t>(net.borehole_domain())];
    EXPECT_NEAR(hole.area, ring_area, 1e-12 * ring_area);
    const double rr = pack.borehole_ring_radius;
    EXPECT_NEAR(domain_solid_area(net, net.borehole_domain(), pack.centres, pack.radii),
                0.5 * rr * rr * (pack.borehole_ring_count - 2) * pi, 1e-9 * rr * rr);

    // Open the ring: drop the channel between two consecutive ring disks. The hole
    // merges with the domain behind that channel; the centre still lies in it.
    const std::int32_t a = sorted[0], b = sorted[1];
    const std::int32_t k = net.find_channel(a, b);
    ASSERT_GE(k, 0);
    const FlowChannel& opened = net.channels()[static_cast<std::size_t>(k)];
    const std::int32_t behind =
        opened.plus_side == net.borehole_domain() ? opened.minus_side : opened.plus_side;
    ASSERT_TRUE(is_domain(behind));
    const double merged = ring_area + net.domains()[static_cast<std::size_t>(behind)].area;
    Pairs fewer;
    for (const auto& q : pairs)
        if (!((q.first == a && q.second == b) || (q.first == b && q.second == a)))
            fewer.push_back(q);
    FlowNetwork cracked;
    cracked.rebuild({pack.centres, pack.radii, fewer, ring, 0.02, 0.02});
    ASSERT_GE(cracked.borehole_domain(), 0);
    EXPECT_FALSE(cracked.borehole_intact());
    EXPECT_EQ(cracked.domain_count(), net.domain_count() - 1);
    EXPECT_NEAR(cracked.domains()[static_cast<std::size_t>(cracked.borehole_domain())].area, merged,
                1e-12 * merged);
}

TEST(FlowNetwork, RejectsBadInput) {
    Graph g;
    g.loop(square(g, {0.1, 0.1}, 0.2));
    g.add({0.1, 0.1}); // coincides with particle 0
    auto rebuild_with = [&](Pairs pairs) {
        FlowNetwork net;
        net.rebuild({g.position, g.radius, pairs, {}, 1.0, 1.0});
    };
    EXPECT_NO_THROW(rebuild_with(g.pairs));
    EXPECT_THROW(rebuild_with({{0, 0}}), std::invalid_argument);
    EXPECT_THROW(rebuild_with({{0, 9}}), std::invalid_argument);
    EXPECT_THROW(rebuild_with({{-1, 2}}), std::invalid_argument);
    EXPECT_THROW(rebuild_with({{0, 1}, {1, 2}, {1, 0}}), std::invalid_argument);
    EXPECT_THROW(rebuild_with({{0, 1}, {0, 1}}), std::invalid_argument);
    EXPECT_THROW(rebuild_with({{0, 4}}), std::invalid_argument);
    FlowNetwork net;
    const std::vector<double> short_radius(2, 1.0);
    EXPECT_THROW(net.rebuild({g.position, short_radius, g.pairs, {}, 1.0, 1.0}),
                 std::invalid_argument);
    EXPECT_THROW(net.rebuild({g.position, g.radius, g.pairs, {}, 0.0, 1.0}), std::invalid_argument);
    const std::vector<std::int32_t> bad_ring{0, 1, 99};
    EXPECT_THROW(net.rebuild({g.position, g.radius, g.pairs, bad_ring, 1.0, 1.0}),
                 std::invalid_argument);
    // An empty network and one without channels.
    EXPECT_NO_THROW(net.rebuild({{}, {}, {}, {}, 1.0, 1.0}));
    EXPECT_EQ(net.domain_count(), 0);
    EXPECT_NO_THROW(net.rebuild({g.position, g.radius, {}, {}, 1.0, 1.0}));
    EXPECT_EQ(net.domain_count(), 0);
    EXPECT_EQ(net.statistics().isolated_particles, 5);
}

TEST(FlowNetwork, CrossingChannelsAreFound) {
    // The diagonals of a square cross; its sides and a shared end point do not.
    Graph g;
    const auto s = square(g, {0.1, 0.1}, 0.2);
    g.loop(s);
    EXPECT_TRUE(find_crossing_channels(g.position, g.pairs).empty());
    g.join(s[0], s[2]);
    EXPECT_TRUE(find_crossing_channels(g.position, g.pairs).empty());
    g.join(s[1], s[3]);
    const auto crossings = find_crossing_channels(g.position, g.pairs);
    ASSERT_EQ(crossings.size(), 1u);
    EXPECT_EQ(crossings[0], (std::pair<std::int32_t, std::int32_t>{4, 5}));
#ifndef NDEBUG
    EXPECT_THROW(g.build(), SimulationError); // checked in debug builds only
#endif
}
