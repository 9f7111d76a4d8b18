#pragma once

// The topology of the flow network of spec section 8: the planar graph joining the
// centres of adjoining pairs, whose edges are the CHANNELS and whose bounded faces
// are the DOMAINS. docs/fluid-network.md describes the conventions:
//   - half-edge h = 2k runs i -> j of channel k, h = 2k + 1 runs j -> i;
//   - every face lies on the LEFT of the half-edges that bound it, so a domain's
//     outer boundary runs counter-clockwise and its holes clockwise;
//   - next(h) for h = u -> v is the half-edge out of v just CLOCKWISE of v -> u.

#include "core/vec2.hpp"
#include "model/walls.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace hfdem {

using ParticlePair = std::pair<std::int32_t, std::int32_t>;

// What lies across one side of a channel: a domain id (>= 0) or the reservoir of a
// specimen side, coded -1 - side: -1 left, -2 right, -3 bottom, -4 top (the node
// codes of fluid_graph.hpp).
constexpr std::int32_t boundary_code(WallSide side) {
    return -1 - static_cast<std::int32_t>(side);
}
constexpr bool is_domain(std::int32_t side) {
    return side >= 0;
}
constexpr WallSide boundary_side(std::int32_t code) {
    return static_cast<WallSide>(-1 - code);
}
// The side of the rectangle [0, width] x [0, height] nearest to `point` (ties:
// left, right, bottom, top, in that order).
WallSide nearest_side(Vec2 point, double width, double height);

// What the network is built from. The caller decides adjacency (bonded, in contact,
// or broken with a gap below g_s); the pairs must be distinct, i != j, and their
// segments must not cross (checked in debug builds).
struct FlowNetworkInput {
    std::span<const Vec2> position;
    std::span<const double> radius;
    std::span<const ParticlePair> adjoining;
    std::span<const std::int32_t> borehole_ring; // may be empty: no borehole
    double width = 0.0;                          // specimen outline [0, width] x [0, height]
    double height = 0.0;
};

// One corner of a domain: the arc of `particle` that lies inside the domain runs
// counter-clockwise from e_a = unit(x_next - x) to e_b = unit(x_prev - x), so E19
// is f = P r t R(e_a - e_b), R(x, y) = (y, -x). A dangling end has next == prev
// (a full turn: no net force).
struct FlowCorner {
    std::int32_t particle = 0;
    std::int32_t next = 0;    // the particle after it along the boundary walk
    std::int32_t prev = 0;    // the particle before it
    std::int32_t channel = 0; // the channel (particle, next)
};

// One closed boundary walk: corners [corner_begin, corner_end).
struct FlowCycle {
    std::int32_t corner_begin = 0;
    std::int32_t corner_end = 0;
};

// A domain: its cycles [cycle_begin, cycle_end), the outer boundary (counter-
// clockwise) first, then the outer walks of components floating inside it
// (clockwise); its corners are those of its cycles, [corner_begin, corner_end).
struct FlowDomain {
    std::int32_t cycle_begin = 0;
    std::int32_t cycle_end = 0;
    std::int32_t corner_begin = 0;
    std::int32_t corner_end = 0;
    double area = 0.0; // polygon area (outer minus holes), m^2, from update_areas
};

// A channel: the adjoining pair (i, j) as given, n from i to j, s = z x n. The
// domain (or specimen side) on its +s side is left of i -> j. When both sides
// are the same the channel carries no flow (a dangling edge or a bridge).
struct FlowChannel {
    std::int32_t i = 0;
    std::int32_t j = 0;
    std::int32_t plus_side = 0;
    std::int32_t minus_side = 0;
};

// A connected component of the graph (isolated particles are not components).
struct FlowComponent {
    std::int32_t exterior_cycle = 0;  // its outer walk (clockwise), an index into cycles()
    std::int32_t container = -1;      // the domain it floats in, -1 at the top level
    std::int32_t lowest_particle = 0; // smallest (x, y): the outer walk passes west of it
    std::int32_t particle_count = 0;
};

struct FlowNetworkStatistics {
    std::int32_t components = 0;
    std::int32_t nested_components = 0;  // components floating inside a domain
    std::int32_t isolated_particles = 0; // no adjoining pair: not part of any face
    std::int32_t boundary_channels = 0;  // at least one side on a specimen side
    std::int32_t no_flow_channels = 0;   // the same domain or side on both sides
    std::int32_t degenerate_domains = 0; // area <= 0 at the rebuild (crossing input)
};

class FlowNetwork {
  public:
    // Builds the network from scratch. Throws std::invalid_argument on a bad input
    // (sizes, ids, i == j, duplicate pairs, coincident centres) and, in debug
    // builds, SimulationError on crossing channels. Allocation-free once the
    // buffers have grown to the network's size.
    void rebuild(const FlowNetworkInput& input);

    // Recomputes every domain's area from the current positions: O(corners), no
    // allocation.
    void update_areas(std::span<const Vec2> position);
    // One domain's polygon area at `position` (outer boundary minus holes), m^2; inline
    // (the fluid stage's per-domain pass).
    double polygon_area(std::int32_t domain, std::span<const Vec2> position) const;
    // The same, stored as the domain's area and returned.
    double update_area(std::int32_t domain, std::span<const Vec2> position) {
        const double a = polygon_area(domain, position);
        domains_[static_cast<std::size_t>(domain)].area = a;
        return a;
    }
    // An upper bound on the length of the domain's boundary walks (outer and holes) at
    // `position`, m, without square roots: each edge counted as max(|dx|, |dy|) +
    // 0.41422 min(|dx|, |dy|) (>= its length, at most 8.3 % more). Its own loop, so that
    // every area comes from the one polygon_area (the same bits under any contraction).
    double perimeter_bound(std::int32_t domain, std::span<const Vec2> position) const;

    std::int32_t particle_count() const { return particle_count_; }
    double width() const { return width_; }
    double height() const { return height_; }
    std::int32_t domain_count() const { return static_cast<std::int32_t>(domains_.size()); }
    std::span<const FlowDomain> domains() const { return domains_; }
    std::span<const FlowChannel> channels() const { return channels_; }
    std::span<const FlowCycle> cycles() const { return cycles_; }
    std::span<const FlowCorner> corners() const { return corners_; }
    std::span<const FlowComponent> components() const { return components_; }
    const FlowNetworkStatistics& statistics() const { return statistics_; }

    std::span<const FlowCorner> corners(std::int32_t domain) const;
    std::span<const FlowCycle> cycles(std::int32_t domain) const;
    std::span<const FlowCorner> cycle_corners(const FlowCycle& cycle) const;
    // The outer walks of the top-level components (what borders the specimen sides).
    std::span<const FlowCycle> exterior_cycles() const;

    // The corners of a particle, in increasing corner index (for a per-particle
    // gather of E19 forces in a fixed order).
    std::span<const std::int32_t> particle_corners(std::int32_t particle) const;

    // The domain that contains the borehole's centre (the centroid of the ring),
    // -1 with no ring or when the centre lies outside every domain.
    std::int32_t borehole_domain() const { return borehole_domain_; }
    // True when the borehole domain is bounded by exactly the ring particles.
    bool borehole_intact() const { return borehole_intact_; }

    // Half-edge queries (for the old -> new domain transfer).
    // The channel joining i and j, -1 if they do not adjoin.
    std::int32_t find_channel(std::int32_t i, std::int32_t j) const;
    // What lies left of half-edge h (channel h / 2; even: i -> j, odd: j -> i).
    std::int32_t left_of(std::int32_t halfedge) const;
    bool has_channels(std::int32_t particle) const;
    // What lies next to `particle` in the direction `direction` (which must not be
    // along one of its channels), with the network's corners at `position`.
    std::int32_t side_in_direction(std::int32_t particle, Vec2 direction,
                                   std::span<const Vec2> position) const;
    // The domain containing `point` (winding number over each domain's cycles), -1
    // when none does. O(corners).
    std::int32_t locate(Vec2 point, std::span<const Vec2> position) const;
    // The winding number of `point` about one cycle at `position`.
    int winding_number(const FlowCycle& cycle, Vec2 point, std::span<const Vec2> position) const;

  private:
    // The out-half-edge of `particle` whose corner (counter-clockwise from it to the
    // next one) contains `direction`.
    std::int32_t halfedge_in_direction(std::int32_t particle, Vec2 direction,
                                       std::span<const Vec2> position) const;
    std::int32_t origin(std::int32_t h) const;
    std::int32_t target(std::int32_t h) const;
    void build_halfedges(const FlowNetworkInput& input);
    void walk_faces();
    void find_components(std::span<const Vec2> position);
    void nest_components(std::span<const Vec2> position);
    void lay_out_domains();
    void assign_channel_sides(std::span<const Vec2> position);
    void index_particle_corners();
    void find_borehole(const FlowNetworkInput& input);

    std::int32_t particle_count_ = 0;
    double width_ = 0.0;
    double height_ = 0.0;

    std::vector<FlowChannel> channels_;
    std::vector<FlowDomain> domains_;
    std::vector<FlowCycle> cycles_;
    std::vector<FlowCorner> corners_;
    std::vector<std::int32_t> corner_particle_; // corners_[q].particle, packed for update_areas
    std::vector<FlowComponent> components_;
    std::int32_t exterior_cycle_begin_ = 0;
    std::vector<std::int32_t> particle_corner_begin_;
    std::vector<std::int32_t> particle_corner_;
    std::int32_t borehole_domain_ = -1;
    bool borehole_intact_ = false;
    FlowNetworkStatistics statistics_;

    // Half-edge structure: out-half-edges of each particle sorted counter-clockwise.
    std::vector<std::int32_t> out_begin_;
    std::vector<std::int32_t> out_;
    std::vector<double> angle_; // pseudo-angle of each half-edge at the rebuild
    std::vector<std::int32_t> slot_;
    std::vector<std::int32_t> next_;

    // Scratch of the rebuild (kept to stay allocation-free).
    std::vector<std::int32_t> cursor_;
    std::vector<std::int32_t> walk_;       // half-edges, cycle by cycle
    std::vector<std::int32_t> walk_begin_; // walk cycle c: walk_[walk_begin_[c], walk_begin_[c+1])
    std::vector<std::int32_t> cycle_of_;   // walk cycle of each half-edge
    std::vector<std::int32_t> walk_component_;
    std::vector<std::int32_t> walk_domain_; // domain of each walk cycle, -1 top-level exterior
    std::vector<std::int32_t> grid_start_;  // ray-cast grid of nest_components
    std::vector<std::int32_t> grid_items_;
    std::vector<std::int32_t> component_order_;
    std::vector<std::int32_t> parent_;
    std::vector<std::int32_t> particle_component_;
    std::vector<std::int32_t> component_container_walk_;
    std::vector<std::int32_t> slot_walk_; // layout slot -> walk cycle
    std::vector<std::int32_t> marker_;
};

// Twice the signed area by the shoelace formula, each cycle's terms relative to the
// domain's first corner (a closed walk's sum does not depend on the reference point), to
// keep the round-off at the scale of the pores rather than of the specimen. Hole walks
// run clockwise and subtract themselves.
inline double FlowNetwork::polygon_area(std::int32_t domain, std::span<const Vec2> position) const {
    const FlowDomain& d = domains_[static_cast<std::size_t>(domain)];
    const std::int32_t* p = corner_particle_.data();
    const Vec2* x = position.data();
    const Vec2 ref = x[p[d.corner_begin]];
    double twice = 0.0;
    for (std::int32_t c = d.cycle_begin; c < d.cycle_end; ++c) {
        // Consecutive corners of a cycle are consecutive particles of the walk.
        const FlowCycle& cy = cycles_[static_cast<std::size_t>(c)];
        const Vec2 first = x[p[cy.corner_begin]] - ref;
        Vec2 a = first;
        for (std::int32_t q = cy.corner_begin + 1; q < cy.corner_end; ++q) {
            const Vec2 b = x[p[q]] - ref;
            twice += cross(a, b);
            a = b;
        }
        twice += cross(a, first);
    }
    return 0.5 * twice;
}

inline double FlowNetwork::perimeter_bound(std::int32_t domain,
                                           std::span<const Vec2> position) const {
    const FlowDomain& d = domains_[static_cast<std::size_t>(domain)];
    const std::int32_t* p = corner_particle_.data();
    const Vec2* x = position.data();
    // sqrt(a^2 + b^2) <= a + (sqrt(2) - 1) b for a >= b >= 0 (the chord of a convex
    // function); the constant is rounded up.
    constexpr double octagon = 0.41421356237309516;
    double length = 0.0;
    for (std::int32_t c = d.cycle_begin; c < d.cycle_end; ++c) {
        const FlowCycle& cy = cycles_[static_cast<std::size_t>(c)];
        Vec2 a = x[p[cy.corner_end - 1]];
        for (std::int32_t q = cy.corner_begin; q < cy.corner_end; ++q) {
            const Vec2 b = x[p[q]];
            const double dx = std::abs(b.x - a.x), dy = std::abs(b.y - a.y);
            length += std::max(dx, dy) + octagon * std::min(dx, dy);
            a = b;
        }
    }
    return length;
}

// The part of the corner particles' disks that lies inside `domain`'s polygon:
// sum of r^2 theta / 2 over its corners (theta the corner's arc angle), m^2.
double domain_solid_area(const FlowNetwork& network, std::int32_t domain,
                         std::span<const Vec2> position, std::span<const double> radius);

// Pairs of channels (indices into `adjoining`) whose segments cross properly
// (sharing an end point is not a crossing). Uses a cell grid: O(channels).
std::vector<std::pair<std::int32_t, std::int32_t>>
find_crossing_channels(std::span<const Vec2> position, std::span<const ParticlePair> adjoining);

} // namespace hfdem
