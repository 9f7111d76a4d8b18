// The face walk against an independent construction on random packings: a
// brute-force "smallest clockwise turn" walk with atan2 (no sort), its own
// components and outer faces (the most negative area of each component), and
// point location by the angle-sum winding number over all of its cycles.

#include "core/constants.hpp"
#include "core/random.hpp"
#include "fluid/corner_geometry.hpp"
#include "fluid/flow_network.hpp"
#include "mechanics/neighbour_grid.hpp"
#include "packing/packing.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <gtest/gtest.h>
#include <limits>
#include <utility>
#include <vector>

using namespace hfdem;

namespace {

using Pairs = std::vector<ParticlePair>;
using Directed = std::pair<std::int32_t, std::int32_t>;

std::size_t at(std::int32_t i) {
    return static_cast<std::size_t>(i);
}

struct Specimen {
    Packing pack;
    Pairs touching;
    double size = 0.0;
};

// A small packed square (about 180 disks of model B radii), its touching pairs.
Specimen small_packing(std::uint64_t seed, double size = 0.02) {
    PackingParameters p;
    p.shape.width = p.shape.height = size;
    p.radius_min = 0.5e-3;
    p.radius_max = 1.0e-3;
    p.seed = seed;
    Specimen s;
    s.pack = pack_specimen(p);
    s.size = size;
    NeighbourGrid grid;
    grid.find_pairs(s.pack.centres, s.pack.radii, p.contact_tolerance, s.touching);
    return s;
}

// The independent construction.
struct Oracle {
    std::vector<Directed> halfedge;
    std::vector<std::vector<std::int32_t>> neighbours; // per particle
    std::vector<std::vector<std::int32_t>> outgoing;   // per particle: half-edge to each neighbour
    std::int32_t id(Directed d) const {
        const auto& n = neighbours[at(d.first)];
        for (std::size_t k = 0; k < n.size(); ++k)
            if (n[k] == d.second)
                return outgoing[at(d.first)][k];
        ADD_FAILURE() << "no half-edge " << d.first << " -> " << d.second;
        return 0;
    }
    std::vector<std::int32_t> next;
    std::vector<std::int32_t> cycle;             // per half-edge
    std::vector<std::vector<std::int32_t>> walk; // per cycle: its half-edges in order
    std::vector<double> area;                    // per cycle: shoelace, absolute coordinates
    std::vector<std::pair<Vec2, Vec2>> box;      // per cycle: bounding box
    std::vector<std::int32_t> component;         // per cycle
    std::vector<std::int32_t> exterior;          // per component: its most negative cycle
};

Oracle brute_force_faces(const std::vector<Vec2>& x, const Pairs& pairs) {
    Oracle o;
    o.neighbours.resize(x.size());
    o.outgoing.resize(x.size());
    auto& neighbours = o.neighbours;
    for (const auto& [i, j] : pairs) {
        o.outgoing[at(i)].push_back(static_cast<std::int32_t>(o.halfedge.size()));
        o.halfedge.emplace_back(i, j);
        o.outgoing[at(j)].push_back(static_cast<std::int32_t>(o.halfedge.size()));
        o.halfedge.emplace_back(j, i);
        neighbours[at(i)].push_back(j);
        neighbours[at(j)].push_back(i);
    }
    // next(u -> v) = v -> w with the smallest clockwise turn from v -> u to v -> w.
    for (const auto& [u, v] : o.halfedge) {
        const Vec2 back = x[at(u)] - x[at(v)];
        double best = std::numeric_limits<double>::infinity();
        std::int32_t choice = -1;
        for (const std::int32_t w : neighbours[at(v)]) {
            const Vec2 out = x[at(w)] - x[at(v)];
            double cw = std::atan2(cross(out, back), dot(out, back));
            if (cw <= 0.0)
                cw += 2.0 * pi;
            if (cw < best) {
                best = cw;
                choice = w;
            }
        }
        o.next.push_back(o.id({v, choice}));
    }
    o.cycle.assign(o.halfedge.size(), -1);
    for (std::size_t h0 = 0; h0 < o.halfedge.size(); ++h0) {
        if (o.cycle[h0] >= 0)
            continue;
        o.walk.emplace_back();
        double twice = 0.0;
        Vec2 lo = x[at(o.halfedge[h0].first)], hi = lo;
        auto h = static_cast<std::int32_t>(h0);
        do {
            o.cycle[at(h)] = static_cast<std::int32_t>(o.walk.size()) - 1;
            o.walk.back().push_back(h);
            const Vec2 a = x[at(o.halfedge[at(h)].first)];
            twice += cross(a, x[at(o.halfedge[at(h)].second)]);
            lo = {std::min(lo.x, a.x), std::min(lo.y, a.y)};
            hi = {std::max(hi.x, a.x), std::max(hi.y, a.y)};
            h = o.next[at(h)];
        } while (h != static_cast<std::int32_t>(h0));
        o.area.push_back(0.5 * twice);
        o.box.emplace_back(lo, hi);
    }
    // Components by flood fill; the outer cycle of each is its most negative one.
    std::vector<std::int32_t> comp(x.size(), -1);
    std::int32_t count = 0;
    for (std::size_t s = 0; s < x.size(); ++s) {
        if (comp[s] >= 0 || neighbours[s].empty())
            continue;
        std::vector<std::int32_t> stack{static_cast<std::int32_t>(s)};
        comp[s] = count;
        while (!stack.empty()) {
            const std::int32_t v = stack.back();
            stack.pop_back();
            for (const std::int32_t w : neighbours[at(v)])
                if (comp[at(w)] < 0) {
                    comp[at(w)] = count;
                    stack.push_back(w);
                }
        }
        ++count;
    }
    o.exterior.assign(at(count), -1);
    for (std::size_t c = 0; c < o.walk.size(); ++c) {
        const std::int32_t k = comp[at(o.halfedge[at(o.walk[c][0])].first)];
        o.component.push_back(k);
        if (o.exterior[at(k)] < 0 || o.area[c] < o.area[at(o.exterior[at(k)])])
            o.exterior[at(k)] = static_cast<std::int32_t>(c);
    }
    return o;
}

// Winding number as the sum of the angles the cycle's edges subtend at p.
int angle_winding(const Oracle& o, std::size_t c, const std::vector<Vec2>& x, Vec2 p) {
    const auto& [lo, hi] = o.box[c];
    if (p.x < lo.x || p.x > hi.x || p.y < lo.y || p.y > hi.y)
        return 0;
    double sum = 0.0;
    for (const std::int32_t h : o.walk[c]) {
        const Vec2 a = x[at(o.halfedge[at(h)].first)] - p;
        const Vec2 b = x[at(o.halfedge[at(h)].second)] - p;
        sum += std::atan2(cross(a, b), dot(a, b));
    }
    return static_cast<int>(std::lround(sum / (2.0 * pi)));
}

// The bounded cycle with the smallest area around p: the face that holds p.
std::int32_t oracle_locate(const Oracle& o, const std::vector<Vec2>& x, Vec2 p) {
    std::int32_t best = -1;
    for (std::size_t c = 0; c < o.walk.size(); ++c) {
        if (o.exterior[at(o.component[c])] == static_cast<std::int32_t>(c))
            continue;
        if (best >= 0 && o.area[c] >= o.area[at(best)])
            continue;
        if (angle_winding(o, c, x, p) != 0)
            best = static_cast<std::int32_t>(c);
    }
    return best;
}

std::int32_t oracle_cycle_of(const Oracle& o, const FlowCorner& c) {
    return o.cycle[at(o.id({c.particle, c.next}))];
}

// Every comparison between the network and the oracle for one graph.
void expect_matches_oracle(const std::vector<Vec2>& x, const std::vector<double>& r,
                           const Pairs& pairs, double size, std::uint64_t seed) {
    FlowNetwork net;
    net.rebuild({x, r, pairs, {}, size, size});
    const Oracle o = brute_force_faces(x, pairs);

    // 1. Each half-edge is exactly one corner, and the walk's successor is the oracle's.
    ASSERT_EQ(net.corners().size(), o.halfedge.size());
    std::vector<int> seen(o.halfedge.size(), 0);
    for (const FlowCorner& c : net.corners()) {
        const std::int32_t in = o.id({c.prev, c.particle});
        const std::int32_t out = o.id({c.particle, c.next});
        ++seen[at(out)];
        EXPECT_EQ(o.next[at(in)], out);
        EXPECT_EQ(o.halfedge[at(out)].first, c.particle);
        const FlowChannel& ch = net.channels()[at(c.channel)];
        EXPECT_TRUE((ch.i == c.particle && ch.j == c.next) ||
                    (ch.j == c.particle && ch.i == c.next));
    }
    for (const int k : seen)
        EXPECT_EQ(k, 1);
    // 2. The cycles are the oracle's, as sets of half-edges; outer walks identified.
    ASSERT_EQ(net.cycles().size(), o.walk.size());
    for (const FlowCycle& cy : net.cycles()) {
        const auto corners = net.cycle_corners(cy);
        const std::int32_t oc = oracle_cycle_of(o, corners[0]);
        EXPECT_EQ(corners.size(), o.walk[at(oc)].size());
        for (const FlowCorner& c : corners)
            EXPECT_EQ(oracle_cycle_of(o, c), oc);
    }
    ASSERT_EQ(net.components().size(), o.exterior.size());
    std::vector<int> is_exterior(o.walk.size(), 0);
    for (const std::int32_t c : o.exterior)
        is_exterior[at(c)] = 1;
    for (const FlowComponent& comp : net.components()) {
        const FlowCycle& cy = net.cycles()[at(comp.exterior_cycle)];
        EXPECT_EQ(is_exterior[at(oracle_cycle_of(o, net.cycle_corners(cy)[0]))], 1);
    }
    // Euler: bounded faces = E - V + C over the particles with channels.
    EXPECT_EQ(net.domain_count(),
              static_cast<std::int32_t>(pairs.size()) -
                  (static_cast<std::int32_t>(x.size()) - net.statistics().isolated_particles) +
                  static_cast<std::int32_t>(o.exterior.size()));
    // 3. Every domain has a positive area, and each outer cycle is an oracle face.
    double total = 0.0;
    for (std::int32_t d = 0; d < net.domain_count(); ++d) {
        const double a = net.domains()[at(d)].area;
        EXPECT_GT(a, 0.0);
        total += a;
        const std::int32_t oc = oracle_cycle_of(o, net.corners(d)[0]);
        EXPECT_EQ(is_exterior[at(oc)], 0);
        EXPECT_NEAR(net.polygon_area(d, x), a, 1e-18);
    }
    // 4. The domains fill what the top-level outer boundaries enclose: the sum of
    // their areas is minus the oracle area of those outer cycles.
    double enclosed = 0.0;
    for (std::size_t k = 0; k < o.exterior.size(); ++k) {
        const std::int32_t ext = o.exterior[k];
        const Vec2 p = x[at(o.halfedge[at(o.walk[at(ext)][0])].first)];
        // Top level: no bounded cycle of another component holds its particle.
        bool nested = false;
        for (std::size_t c = 0; c < o.walk.size() && !nested; ++c)
            nested = o.component[c] != static_cast<std::int32_t>(k) && is_exterior[c] == 0 &&
                     angle_winding(o, c, x, p) != 0;
        if (!nested)
            enclosed -= o.area[at(ext)];
    }
    EXPECT_NEAR(total, enclosed, 1e-12 * size * size);
    // 5. Random points lie in at most one domain, the oracle's face.
    Random rng(seed);
    for (int k = 0; k < 100; ++k) {
        const Vec2 p{rng.uniform(0.0, size), rng.uniform(0.0, size)};
        int holders = 0;
        std::int32_t mine = -1;
        for (std::int32_t d = 0; d < net.domain_count(); ++d) {
            int w = 0;
            for (const FlowCycle& cy : net.cycles(d))
                w += net.winding_number(cy, p, x);
            if (w != 0) {
                EXPECT_EQ(w, 1);
                ++holders;
                mine = d;
            }
        }
        const std::int32_t expected = oracle_locate(o, x, p);
        if (expected < 0) {
            EXPECT_EQ(holders, 0);
        } else {
            ASSERT_EQ(holders, 1);
            EXPECT_EQ(oracle_cycle_of(o, net.corners(mine)[0]), expected);
            EXPECT_EQ(net.locate(p, x), mine);
        }
    }
    // 6. E19 at uniform pressure: a particle whose corners all lie in domains feels
    // no net force; every particle's corners tile its full circle.
    std::vector<int> exposed(x.size(), 0);
    for (const FlowCycle& cy : net.exterior_cycles())
        for (const FlowCorner& c : net.cycle_corners(cy))
            exposed[at(c.particle)] = 1;
    int interior = 0;
    for (std::int32_t v = 0; v < static_cast<std::int32_t>(x.size()); ++v) {
        Vec2 f{};
        double turn = 0.0;
        for (const std::int32_t q : net.particle_corners(v)) {
            const CornerDirections e = corner_directions(net.corners()[at(q)], x);
            f += arc_pressure_direction(e.e_a, e.e_b);
            turn += arc_angle(e.e_a, e.e_b);
        }
        if (!net.has_channels(v))
            continue;
        EXPECT_NEAR(turn, 2.0 * pi, 1e-12);
        if (exposed[at(v)] == 0) {
            EXPECT_LT(norm(f), 1e-13);
            ++interior;
        }
    }
    EXPECT_GT(interior, 0);
}

// The touching pairs with a random fraction removed (dangling edges, isolated
// particles, several components).
Pairs thinned(const Pairs& all, double drop, std::uint64_t seed) {
    Random rng(seed);
    Pairs kept;
    for (const auto& p : all)
        if (rng.uniform() >= drop)
            kept.push_back(p);
    return kept;
}

} // namespace

TEST(FlowNetworkFaces, WalkMatchesBruteForceOnRandomPackings) {
    for (const std::uint64_t seed : {1u, 2u, 3u}) {
        const Specimen s = small_packing(seed);
        ASSERT_GT(s.pack.centres.size(), 100u);
        for (const double drop : {0.0, 0.2, 0.45}) {
            SCOPED_TRACE(testing::Message() << "seed " << seed << " drop " << drop);
            expect_matches_oracle(s.pack.centres, s.pack.radii, thinned(s.touching, drop, seed),
                                  s.size, seed);
        }
    }
}

TEST(FlowNetworkFaces, FloatingClusterInsideAnAnnularCrack) {
    // Cut every pair that straddles a circle: the disks inside float in the crack
    // domain that the cut leaves, as a hole of it.
    const Specimen s = small_packing(4);
    const Vec2 c{0.01, 0.01};
    const double cut = 4e-3;
    Pairs kept;
    for (const auto& [i, j] : s.touching) {
        const bool a = norm(s.pack.centres[at(i)] - c) < cut;
        const bool b = norm(s.pack.centres[at(j)] - c) < cut;
        if (a == b)
            kept.emplace_back(i, j);
    }
    FlowNetwork net;
    net.rebuild({s.pack.centres, s.pack.radii, kept, {}, s.size, s.size});
    EXPECT_GE(net.statistics().nested_components, 1);
    bool holed = false;
    for (std::int32_t d = 0; d < net.domain_count(); ++d)
        holed = holed || net.cycles(d).size() > 1;
    EXPECT_TRUE(holed);
    expect_matches_oracle(s.pack.centres, s.pack.radii, kept, s.size, 4);
}
