// The flow network at full size: the model B specimen (about 19,800 disks) with its
// borehole, the rebuild time, a crack that merges a row of domains, and thousands
// of random topology changes that must conserve the domains' content (seconds).

#include "core/constants.hpp"
#include "core/random.hpp"
#include "fluid/corner_geometry.hpp"
#include "fluid/domain_transfer.hpp"
#include "fluid/flow_network.hpp"
#include "mechanics/neighbour_grid.hpp"
#include "packing/packing.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <gtest/gtest.h>
#include <numeric>
#include <vector>

using namespace hfdem;

namespace {

using Pairs = std::vector<ParticlePair>;
using Clock = std::chrono::steady_clock;

std::size_t at(std::int32_t i) {
    return static_cast<std::size_t>(i);
}

double milliseconds_since(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

double sum(const std::vector<double>& v) {
    return std::accumulate(v.begin(), v.end(), 0.0);
}

struct Specimen {
    Packing pack;
    std::vector<std::int32_t> ring;
    Pairs touching;
    double size = 0.0;
};

Specimen packed(double size, double hole, std::uint64_t seed) {
    PackingParameters p;
    p.shape.width = p.shape.height = size;
    p.shape.borehole_diameter = hole;
    p.radius_min = 0.5e-3;
    p.radius_max = 1.0e-3;
    p.seed = seed;
    Specimen s;
    s.size = size;
    s.pack = pack_specimen(p);
    for (std::size_t k = 0; k < s.pack.roles.size(); ++k)
        if (s.pack.roles[k] == PackingRole::borehole_ring)
            s.ring.push_back(static_cast<std::int32_t>(k));
    NeighbourGrid grid;
    grid.find_pairs(s.pack.centres, s.pack.radii, p.contact_tolerance, s.touching);
    return s;
}

} // namespace

TEST(FlowNetworkValidation, ModelBSpecimenRebuildTime) {
    // Model B of docs/packing.md: 200 x 200 mm, 20 mm borehole, r in [0.5, 1.0] mm.
    const Specimen s = packed(0.2, 0.02, 1);
    const auto& x = s.pack.centres;
    const FlowNetworkInput input{x, s.pack.radii, s.touching, s.ring, s.size, s.size};
    FlowNetwork net;
    net.rebuild(input); // grows the buffers
    std::vector<double> rebuild_ms;
    for (int k = 0; k < 15; ++k) {
        const auto t0 = Clock::now();
        net.rebuild(input);
        rebuild_ms.push_back(milliseconds_since(t0));
    }
    std::vector<double> area_ms;
    for (int k = 0; k < 15; ++k) {
        const auto t0 = Clock::now();
        for (int q = 0; q < 10; ++q)
            net.update_areas(x);
        area_ms.push_back(milliseconds_since(t0) / 10.0);
    }
    auto t0 = Clock::now();
    const auto crossings = find_crossing_channels(x, s.touching);
    const double crossing_ms = milliseconds_since(t0);
    EXPECT_TRUE(crossings.empty());

    const auto n = static_cast<std::int32_t>(x.size());
    const auto e = static_cast<std::int32_t>(s.touching.size());
    const FlowNetworkStatistics& st = net.statistics();
    // Euler: bounded faces = E - V + C.
    EXPECT_EQ(net.domain_count(), e - (n - st.isolated_particles) + st.components);
    EXPECT_EQ(st.degenerate_domains, 0);
    double total = 0.0;
    for (const FlowDomain& d : net.domains()) {
        EXPECT_GT(d.area, 0.0);
        total += d.area;
    }
    // The domains fill what the outer boundary encloses.
    double enclosed = 0.0;
    for (const FlowCycle& cy : net.exterior_cycles())
        for (const FlowCorner& c : net.cycle_corners(cy))
            enclosed -= 0.5 * cross(x[at(c.particle)], x[at(c.next)]);
    EXPECT_NEAR(total, enclosed, 1e-12 * s.size * s.size);
    EXPECT_GT(enclosed, 0.95 * (s.size * s.size - pi * 0.01 * 0.01));
    // The borehole: intact, its area the ring polygon's.
    ASSERT_GE(net.borehole_domain(), 0);
    EXPECT_TRUE(net.borehole_intact());
    const double rr = s.pack.borehole_ring_radius;
    const double big_r = 0.01 + rr;
    const int m = s.pack.borehole_ring_count;
    const double ring_area = 0.5 * m * big_r * big_r * std::sin(2.0 * pi / m);
    EXPECT_NEAR(net.domains()[at(net.borehole_domain())].area, ring_area, 1e-9 * ring_area);
    // E19 at uniform pressure: zero net force on every particle not on the outside.
    std::vector<int> exposed(x.size(), 0);
    for (const FlowCycle& cy : net.exterior_cycles())
        for (const FlowCorner& c : net.cycle_corners(cy))
            exposed[at(c.particle)] = 1;
    double worst = 0.0;
    for (std::int32_t v = 0; v < n; ++v) {
        if (exposed[at(v)] != 0)
            continue;
        Vec2 f{};
        for (const std::int32_t q : net.particle_corners(v)) {
            const CornerDirections d = corner_directions(net.corners()[at(q)], x);
            f += arc_pressure_direction(d.e_a, d.e_b);
        }
        worst = std::max(worst, norm(f));
    }
    EXPECT_LT(worst, 1e-12);

    // A crack: every pair crossing the segment from the hole to 60 mm left of the
    // centre separates. The domains along it and the borehole become one.
    const Vec2 tip{0.04, 0.1005}, mouth{0.1, 0.1005};
    Pairs cracked;
    for (const auto& [i, j] : s.touching) {
        const Vec2 a = x[at(i)], b = x[at(j)];
        const bool straddles = (a.y - tip.y) * (b.y - tip.y) < 0.0;
        const double cross_x = a.x + (tip.y - a.y) * (b.x - a.x) / (b.y - a.y);
        if (!(straddles && cross_x > tip.x && cross_x < mouth.x))
            cracked.emplace_back(i, j);
    }
    FlowNetwork after;
    after.rebuild({x, s.pack.radii, cracked, s.ring, s.size, s.size});
    ASSERT_GE(after.borehole_domain(), 0);
    EXPECT_FALSE(after.borehole_intact());
    DomainTransfer transfer;
    std::vector<double> transfer_ms;
    for (int k = 0; k < 8; ++k) { // the first call grows the buffers
        t0 = Clock::now();
        transfer.compute(net, after, x);
        transfer_ms.push_back(milliseconds_since(t0));
    }
    std::vector<double> v(at(net.domain_count()));
    for (std::int32_t d = 0; d < net.domain_count(); ++d)
        v[at(d)] = net.domains()[at(d)].area * (d == net.borehole_domain() ? 1.0 : 0.002);
    std::vector<double> w(at(after.domain_count()));
    t0 = Clock::now();
    const double out = transfer.apply(v, w);
    const double apply_ms = milliseconds_since(t0);
    EXPECT_EQ(out, 0.0);
    EXPECT_NEAR(sum(w), sum(v), 1e-13 * sum(v));
    const std::int32_t g = transfer.new_group(after.borehole_domain());
    const std::size_t merged = transfer.old_domains(g).size();
    EXPECT_GT(merged, 40u); // the hole and the pores along 50 mm of crack
    double pool = 0.0;
    for (const std::int32_t o : transfer.old_domains(g))
        pool += v[at(o)];
    EXPECT_EQ(w[at(after.borehole_domain())], pool);
    EXPECT_EQ(after.domain_count(), net.domain_count() - static_cast<std::int32_t>(merged) + 1);

    auto least = [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); };
    std::printf("{\"network\": \"model B 200 mm, seed 1\", \"particles\": %d, \"channels\": %d, "
                "\"domains\": %d, \"boundary_channels\": %d, \"components\": %d, "
                "\"isolated\": %d, \"rebuild_ms_min\": %.3f, \"rebuild_ms_median\": %.3f, "
                "\"update_areas_ms_min\": %.3f, \"update_areas_ms_median\": %.3f, "
                "\"crack_merged_domains\": %zu, \"transfer_ms_min\": %.3f, "
                "\"transfer_ms_median\": %.3f, \"apply_ms\": %.3f, \"crossing_check_ms\": %.3f}\n",
                n, e, net.domain_count(), st.boundary_channels, st.components,
                st.isolated_particles, least(rebuild_ms), median(rebuild_ms), least(area_ms),
                median(area_ms), merged, least(transfer_ms), median(transfer_ms), apply_ms,
                crossing_ms);
    RecordProperty("rebuild_ms_median", std::to_string(median(rebuild_ms)));
}

TEST(FlowNetworkValidation, ThousandsOfRandomChangesConserve) {
    // A 40 mm specimen with a borehole; the universe of channels is every pair with
    // a gap below half of r_min. Each of 4,000 changes redraws 1 to 6 random pairs:
    // on with probability 0.9 for a touching pair, 0.1 for the others, so the network
    // flickers about the touching one. A domain closed off the outside is given
    // fresh content, counted as injected.
    const Specimen s = packed(0.04, 0.008, 2);
    const auto& x = s.pack.centres;
    NeighbourGrid grid;
    Pairs universe;
    grid.find_pairs(x, s.pack.radii, 0.25e-3, universe);
    ASSERT_TRUE(find_crossing_channels(x, universe).empty());
    std::vector<char> on(universe.size(), 0);
    {
        std::size_t q = 0;
        for (std::size_t k = 0; k < universe.size(); ++k) {
            while (q < s.touching.size() && s.touching[q] < universe[k])
                ++q;
            on[k] = q < s.touching.size() && s.touching[q] == universe[k];
        }
    }
    const std::vector<char> touching = on;
    Pairs pairs;
    auto input = [&] {
        pairs.clear();
        for (std::size_t k = 0; k < universe.size(); ++k)
            if (on[k])
                pairs.push_back(universe[k]);
        return FlowNetworkInput{x, s.pack.radii, pairs, s.ring, s.size, s.size};
    };
    FlowNetwork before, after;
    before.rebuild(input());
    Random rng(3);
    std::vector<double> v(at(before.domain_count())), w;
    for (double& value : v)
        value = rng.uniform(0.0, 1e-6);
    double total = sum(v);
    double drained = 0.0, worst = 0.0;
    DomainTransfer transfer;
    int opened = 0, unsourced = 0;
    for (int change = 0; change < 4000; ++change) {
        const int toggles = 1 + static_cast<int>(rng.uniform() * 6.0);
        for (int k = 0; k < toggles; ++k) {
            const auto e = static_cast<std::size_t>(rng.uniform() * static_cast<double>(on.size()));
            on[e] = rng.uniform() < (touching[e] ? 0.9 : 0.1);
        }
        after.rebuild(input());
        transfer.compute(before, after, x);
        w.assign(at(after.domain_count()), -1.0);
        drained += transfer.apply(v, w);
        for (std::int32_t g = 0; g < transfer.group_count(); ++g)
            opened += transfer.opened(g) ? 1 : 0;
        for (std::int32_t d = 0; d < after.domain_count(); ++d) {
            ASSERT_GE(w[at(d)], 0.0);
            if (transfer.unsourced(d)) {
                ++unsourced;
                EXPECT_EQ(w[at(d)], 0.0);
                w[at(d)] = rng.uniform(0.0, 1e-6);
                total += w[at(d)];
            }
        }
        const double error = std::abs(sum(w) + drained - total) / total;
        worst = std::max(worst, error);
        ASSERT_LT(error, 1e-12) << "change " << change;
        std::swap(before, after);
        std::swap(v, w);
    }
    EXPECT_GT(opened, 10);
    EXPECT_GT(unsourced, 10);
    EXPECT_GT(drained, 0.0);
    EXPECT_GT(sum(v), 0.5 * total); // most of it is still in the domains
    std::printf("{\"changes\": 4000, \"particles\": %zu, \"universe\": %zu, "
                "\"domains_at_end\": %d, \"worst_relative_error\": %.3e, "
                "\"opened_groups\": %d, \"unsourced_domains\": %d, "
                "\"drained_fraction\": %.4f}\n",
                x.size(), universe.size(), before.domain_count(), worst, opened, unsourced,
                drained / total);
}
