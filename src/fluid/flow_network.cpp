// The flow network's face walk. Read top to bottom, rebuild runs the stages in order:
//   half-edges sorted by angle -> face walk -> components and their outer walks ->
//   nesting of floating components -> domain layout -> channel sides -> borehole.
// docs/fluid-network.md explains every convention used here.

#include "fluid/flow_network.hpp"

#include "core/error.hpp"
#include "fluid/corner_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>

namespace hfdem {

namespace {

using Index = std::int32_t;

std::size_t at(Index i) {
    return static_cast<std::size_t>(i);
}

// Below this many domains update_areas runs on one thread (a parallel region costs
// more than the work).
constexpr Index min_parallel_domains = 4096;

// The side of a cell of the ray-cast grid of nest_components, in mean channel
// lengths: large enough that most channels fall in one cell, small enough that a
// cell holds a few dozen items.
constexpr double cells_per_channel = 3.0;

// A cheap angle of direction d, strictly increasing with atan2 measured counter-
// clockwise from +x, in [0, 4): 0 east, 1 north, 2 west, 3 south. Only the order
// matters for the sort around a particle.
double pseudo_angle(Vec2 d) {
    const double p = d.x / (std::abs(d.x) + std::abs(d.y));
    return d.y >= 0.0 ? 1.0 - p : 3.0 + p;
}

// (x, then y): the smallest particle of a component has the whole component east
// of it (or due north), so the direction west of it lies in the outer face.
bool lex_less(Vec2 a, Vec2 b) {
    return a.x < b.x || (a.x == b.x && a.y < b.y);
}

// Counter-clockwise angle from pseudo-angle a to pseudo-angle b, in [0, 4).
double pseudo_turn(double a, double b) {
    const double t = b - a;
    return t < 0.0 ? t + 4.0 : t;
}

[[noreturn]] void reject(const std::string& message) {
    throw std::invalid_argument("FlowNetwork::rebuild: " + message);
}

Index find_root(std::vector<Index>& parent, Index v) {
    while (parent[at(v)] != v) {
        parent[at(v)] = parent[at(parent[at(v)])];
        v = parent[at(v)];
    }
    return v;
}

// Proper crossing of segments ab and cd (strictly opposite orientations).
bool segments_cross(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
    const double o1 = cross(b - a, c - a);
    const double o2 = cross(b - a, d - a);
    const double o3 = cross(d - c, a - c);
    const double o4 = cross(d - c, b - c);
    return ((o1 > 0.0 && o2 < 0.0) || (o1 < 0.0 && o2 > 0.0)) &&
           ((o3 > 0.0 && o4 < 0.0) || (o3 < 0.0 && o4 > 0.0));
}

} // namespace

WallSide nearest_side(Vec2 point, double width, double height) {
    WallSide side = WallSide::left;
    double best = point.x;
    if (width - point.x < best) {
        best = width - point.x;
        side = WallSide::right;
    }
    if (point.y < best) {
        best = point.y;
        side = WallSide::bottom;
    }
    if (height - point.y < best)
        side = WallSide::top;
    return side;
}

std::int32_t FlowNetwork::origin(std::int32_t h) const {
    const FlowChannel& c = channels_[at(h >> 1)];
    return (h & 1) == 0 ? c.i : c.j;
}

std::int32_t FlowNetwork::target(std::int32_t h) const {
    const FlowChannel& c = channels_[at(h >> 1)];
    return (h & 1) == 0 ? c.j : c.i;
}

void FlowNetwork::rebuild(const FlowNetworkInput& input) {
    if (input.radius.size() != input.position.size())
        reject("radius and position sizes differ");
    if (input.position.size() > static_cast<std::size_t>(std::numeric_limits<Index>::max() / 2) ||
        input.adjoining.size() > static_cast<std::size_t>(std::numeric_limits<Index>::max() / 4))
        reject("network too large for 32-bit ids");
    if (!(input.width > 0.0) || !(input.height > 0.0))
        reject("the specimen outline needs a positive width and height");
    particle_count_ = static_cast<Index>(input.position.size());
    width_ = input.width;
    height_ = input.height;

    build_halfedges(input);
#ifndef NDEBUG
    // Spec section 8: planarity is lost only near a gap of 1.46 r_min; a crossing
    // means the caller's separation limit is too large.
    const auto crossings = find_crossing_channels(input.position, input.adjoining);
    if (!crossings.empty())
        throw SimulationError("flow network: channels " + std::to_string(crossings[0].first) +
                              " and " + std::to_string(crossings[0].second) +
                              " cross (is the separation limit g_s too large?)");
#endif
    walk_faces();
    find_components(input.position);
    nest_components(input.position);
    lay_out_domains();
    assign_channel_sides(input.position);
    index_particle_corners();
    update_areas(input.position);
    statistics_.degenerate_domains = 0;
    for (const FlowDomain& d : domains_)
        if (!(d.area > 0.0))
            ++statistics_.degenerate_domains;
    find_borehole(input);
}

// Each particle's out-half-edges, sorted counter-clockwise by angle (ties, which
// only duplicate pairs can give, by target), and next(h): for h = u -> v, the
// half-edge out of v just clockwise of v -> u. So every face lies left of its
// half-edges and a degree-1 particle sends the walk straight back.
void FlowNetwork::build_halfedges(const FlowNetworkInput& input) {
    const Index n = particle_count_;
    const auto e = static_cast<Index>(input.adjoining.size());
    channels_.resize(at(e));
    out_begin_.assign(at(n) + 1, 0);
    for (Index k = 0; k < e; ++k) {
        const auto [i, j] = input.adjoining[at(k)];
        if (i < 0 || j < 0 || i >= n || j >= n)
            reject("pair " + std::to_string(k) + " has a particle id out of range");
        if (i == j)
            reject("pair " + std::to_string(k) + " joins a particle to itself");
        if (input.position[at(i)] == input.position[at(j)])
            reject("pair " + std::to_string(k) + " joins two coincident centres");
        channels_[at(k)] = FlowChannel{i, j, 0, 0};
        ++out_begin_[at(i) + 1];
        ++out_begin_[at(j) + 1];
    }
    for (Index v = 0; v < n; ++v)
        out_begin_[at(v) + 1] += out_begin_[at(v)];
    out_.resize(2 * at(e));
    angle_.resize(2 * at(e));
    slot_.resize(2 * at(e));
    next_.resize(2 * at(e));
    cursor_.assign(out_begin_.begin(), out_begin_.end() - 1);
    for (Index k = 0; k < e; ++k) {
        const FlowChannel& c = channels_[at(k)];
        const Vec2 d = input.position[at(c.j)] - input.position[at(c.i)];
        out_[at(cursor_[at(c.i)]++)] = 2 * k;
        out_[at(cursor_[at(c.j)]++)] = 2 * k + 1;
        angle_[2 * at(k)] = pseudo_angle(d);
        angle_[2 * at(k) + 1] = pseudo_angle(-d);
    }
    for (Index v = 0; v < n; ++v) {
        const Index b = out_begin_[at(v)];
        const Index end = out_begin_[at(v) + 1];
        // Insertion sort: a particle has a handful of channels.
        for (Index s = b + 1; s < end; ++s) {
            const Index h = out_[at(s)];
            const double a = angle_[at(h)];
            const Index t = target(h);
            Index q = s;
            while (q > b) {
                const Index g = out_[at(q - 1)];
                const double ag = angle_[at(g)];
                if (ag < a || (ag == a && target(g) < t))
                    break;
                out_[at(q)] = g;
                --q;
            }
            out_[at(q)] = h;
        }
        for (Index s = b; s < end; ++s) {
            slot_[at(out_[at(s)])] = s;
            if (s > b && target(out_[at(s)]) == target(out_[at(s - 1)]))
                reject("particles " + std::to_string(v) + " and " +
                       std::to_string(target(out_[at(s)])) + " are paired twice");
        }
    }
    for (Index h = 0; h < 2 * e; ++h) {
        const Index v = target(h);
        const Index b = out_begin_[at(v)];
        const Index degree = out_begin_[at(v) + 1] - b;
        const Index s = slot_[at(h ^ 1)] - b;
        next_[at(h)] = out_[at(b + (s + degree - 1) % degree)];
    }
}

// next is a permutation of the half-edges; its cycles are the boundary walks of
// the faces, found in increasing order of their first half-edge.
void FlowNetwork::walk_faces() {
    const auto halfedges = static_cast<Index>(next_.size());
    cycle_of_.assign(at(halfedges), -1);
    walk_.clear();
    walk_begin_.clear();
    for (Index h0 = 0; h0 < halfedges; ++h0) {
        if (cycle_of_[at(h0)] >= 0)
            continue;
        const auto c = static_cast<Index>(walk_begin_.size());
        walk_begin_.push_back(static_cast<Index>(walk_.size()));
        Index h = h0;
        do {
            cycle_of_[at(h)] = c;
            walk_.push_back(h);
            h = next_[at(h)];
        } while (h != h0);
    }
    walk_begin_.push_back(static_cast<Index>(walk_.size()));
}

// Connected components (union-find over the channels), the smallest (x, y)
// particle of each, and its outer walk: the walk through the corner of that
// particle that contains the direction west.
void FlowNetwork::find_components(std::span<const Vec2> position) {
    const Index n = particle_count_;
    parent_.resize(at(n));
    for (Index v = 0; v < n; ++v)
        parent_[at(v)] = v;
    for (const FlowChannel& c : channels_) {
        const Index a = find_root(parent_, c.i);
        const Index b = find_root(parent_, c.j);
        if (a != b)
            parent_[at(std::max(a, b))] = std::min(a, b);
    }
    components_.clear();
    particle_component_.assign(at(n), -1);
    statistics_ = FlowNetworkStatistics{};
    for (Index v = 0; v < n; ++v) {
        if (out_begin_[at(v) + 1] == out_begin_[at(v)]) {
            ++statistics_.isolated_particles;
            continue;
        }
        const Index root = find_root(parent_, v);
        if (particle_component_[at(root)] < 0) {
            particle_component_[at(root)] = static_cast<Index>(components_.size());
            components_.push_back(FlowComponent{-1, -1, v, 0});
        }
        const Index c = particle_component_[at(root)];
        particle_component_[at(v)] = c;
        FlowComponent& comp = components_[at(c)];
        ++comp.particle_count;
        if (lex_less(position[at(v)], position[at(comp.lowest_particle)]))
            comp.lowest_particle = v;
    }
    statistics_.components = static_cast<Index>(components_.size());

    const auto walks = static_cast<Index>(walk_begin_.size()) - 1;
    walk_component_.resize(at(walks));
    for (Index w = 0; w < walks; ++w)
        walk_component_[at(w)] = particle_component_[at(origin(walk_[at(walk_begin_[at(w)])]))];
    walk_domain_.assign(at(walks), 0); // 0: bounded, -1: a component's outer walk
    for (FlowComponent& comp : components_) {
        const Index v = comp.lowest_particle;
        const Index b = out_begin_[at(v)];
        const Index end = out_begin_[at(v) + 1];
        // The corner from out[k] counter-clockwise to out[k + 1] lies left of out[k]:
        // take the last out[k] below west (2), or the last of all when none is.
        Index k = end - 1;
        for (Index s = b; s < end; ++s)
            if (angle_[at(out_[at(s)])] < 2.0)
                k = s;
        comp.exterior_cycle = cycle_of_[at(out_[at(k)])];
        walk_domain_[at(comp.exterior_cycle)] = -1;
    }
}

// A component C floats in the face that holds its smallest particle p. Cast a ray
// from p to the west: C itself lies east of p, so the first thing the ray meets
// belongs to another component D. Hitting a channel, the face is the walk of the
// half-edge with p on its left; hitting a particle exactly (same y), the walk of
// its corner that faces east. A bounded walk is C's container; D's outer walk
// means C sits beside D, in D's container (D's smallest particle lies west of p,
// so D is resolved first). The ray runs along a row of a cell grid of the
// channels' bounding boxes and the particles: O(channels) in all.
void FlowNetwork::nest_components(std::span<const Vec2> position) {
    component_container_walk_.assign(components_.size(), -1);
    if (components_.size() < 2)
        return;
    const Index n = particle_count_;
    const auto e = static_cast<Index>(channels_.size());
    Vec2 lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max()};
    Vec2 hi{-lo.x, -lo.y};
    for (Index v = 0; v < n; ++v)
        if (particle_component_[at(v)] >= 0) {
            lo = {std::min(lo.x, position[at(v)].x), std::min(lo.y, position[at(v)].y)};
            hi = {std::max(hi.x, position[at(v)].x), std::max(hi.y, position[at(v)].y)};
        }
    double length = 0.0;
    for (const FlowChannel& c : channels_)
        length += norm(position[at(c.j)] - position[at(c.i)]);
    // Cells of three mean channel lengths (most channels fall in one cell), at most
    // about 1024 x 1024 of them.
    const double cell =
        std::max(cells_per_channel * length / e, std::max(hi.x - lo.x, hi.y - lo.y) / 1024.0);
    const double inverse = 1.0 / cell;
    const Index nx = static_cast<Index>((hi.x - lo.x) * inverse) + 1;
    const Index ny = static_cast<Index>((hi.y - lo.y) * inverse) + 1;
    auto column = [&](double x) {
        return std::clamp(static_cast<Index>((x - lo.x) * inverse), 0, nx - 1);
    };
    auto row = [&](double y) {
        return std::clamp(static_cast<Index>((y - lo.y) * inverse), 0, ny - 1);
    };
    // Items: channel k as k, particle v as -1 - v; counted, then placed (CSR).
    grid_start_.assign(at(nx) * at(ny) + 1, 0);
    auto for_each_cell = [&](Index k, auto&& f) {
        const Vec2 a = position[at(channels_[at(k)].i)], b = position[at(channels_[at(k)].j)];
        for (Index y = row(std::min(a.y, b.y)); y <= row(std::max(a.y, b.y)); ++y)
            for (Index x = column(std::min(a.x, b.x)); x <= column(std::max(a.x, b.x)); ++x)
                f(y * nx + x);
    };
    for (Index k = 0; k < e; ++k)
        for_each_cell(k, [&](Index c) { ++grid_start_[at(c) + 1]; });
    for (Index v = 0; v < n; ++v)
        if (particle_component_[at(v)] >= 0)
            ++grid_start_[at(row(position[at(v)].y) * nx + column(position[at(v)].x)) + 1];
    for (std::size_t c = 0; c + 1 < grid_start_.size(); ++c)
        grid_start_[c + 1] += grid_start_[c];
    grid_items_.resize(at(grid_start_.back()));
    cursor_.assign(grid_start_.begin(), grid_start_.end() - 1);
    for (Index k = 0; k < e; ++k)
        for_each_cell(k, [&](Index c) { grid_items_[at(cursor_[at(c)]++)] = k; });
    for (Index v = 0; v < n; ++v)
        if (particle_component_[at(v)] >= 0)
            grid_items_[at(
                cursor_[at(row(position[at(v)].y) * nx + column(position[at(v)].x))]++)] = -1 - v;

    component_order_.resize(components_.size());
    for (std::size_t c = 0; c < components_.size(); ++c)
        component_order_[c] = static_cast<Index>(c);
    std::sort(component_order_.begin(), component_order_.end(), [&](Index a, Index b) {
        const Vec2 pa = position[at(components_[at(a)].lowest_particle)];
        const Vec2 pb = position[at(components_[at(b)].lowest_particle)];
        return lex_less(pa, pb) || (!lex_less(pb, pa) && a < b);
    });
    for (const Index c : component_order_) {
        const Vec2 p = position[at(components_[at(c)].lowest_particle)];
        const Index y = row(p.y);
        Index hit = -1; // the half-edge whose walk holds p
        for (Index x = column(p.x); x >= 0 && hit < 0; --x) {
            double nearest = -std::numeric_limits<double>::infinity();
            for (Index q = grid_start_[at(y * nx + x)]; q < grid_start_[at(y * nx + x) + 1]; ++q) {
                const Index item = grid_items_[at(q)];
                if (item < 0) {
                    const Index v = -1 - item;
                    const Vec2 a = position[at(v)];
                    if (a.y == p.y && a.x < p.x && a.x > nearest) {
                        nearest = a.x;
                        hit = halfedge_in_direction(v, {1.0, 0.0}, position);
                    }
                    continue;
                }
                const FlowChannel& ch = channels_[at(item)];
                const Vec2 a = position[at(ch.i)], b = position[at(ch.j)];
                if (!((a.y < p.y && b.y > p.y) || (a.y > p.y && b.y < p.y)))
                    continue; // an end on the ray counts as a particle hit
                const double cx = std::clamp(a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y),
                                             std::min(a.x, b.x), std::max(a.x, b.x));
                // Only hits in this column: one further west is found in its own.
                if (cx < p.x && cx > nearest && column(cx) == x) {
                    nearest = cx;
                    hit = cross(b - a, p - a) > 0.0 ? 2 * item : 2 * item + 1;
                }
            }
        }
        if (hit < 0)
            continue; // top level
        const Index w = cycle_of_[at(hit)];
        component_container_walk_[at(c)] =
            walk_domain_[at(w)] >= 0 ? w : component_container_walk_[at(walk_component_[at(w)])];
    }
}

// Domains are the bounded walks in the order found. A domain's cycles are laid out
// contiguously: its own walk first, then the outer walks of the components that
// float in it (in component order); the outer walks of the top-level components
// follow all domains. Corners follow the same order.
void FlowNetwork::lay_out_domains() {
    const auto walks = static_cast<Index>(walk_begin_.size()) - 1;
    Index domain_count = 0;
    for (Index w = 0; w < walks; ++w)
        if (walk_domain_[at(w)] >= 0)
            walk_domain_[at(w)] = domain_count++;
    statistics_.nested_components = 0;
    for (std::size_t c = 0; c < components_.size(); ++c) {
        const Index container = component_container_walk_[c];
        FlowComponent& comp = components_[c];
        comp.container = container >= 0 ? walk_domain_[at(container)] : -1;
        walk_domain_[at(comp.exterior_cycle)] = comp.container;
        if (container >= 0)
            ++statistics_.nested_components;
    }
    // Cycle slots: count per domain, then place.
    domains_.assign(at(domain_count), FlowDomain{});
    for (Index w = 0; w < walks; ++w)
        if (walk_domain_[at(w)] >= 0)
            ++domains_[at(walk_domain_[at(w)])].cycle_end;
    Index slot = 0;
    for (FlowDomain& d : domains_) {
        d.cycle_begin = slot;
        slot += d.cycle_end;
        d.cycle_end = d.cycle_begin; // filled below
    }
    exterior_cycle_begin_ = slot;
    slot_walk_.assign(at(walks), -1);
    for (Index w = 0; w < walks; ++w) {
        const Index d = walk_domain_[at(w)];
        if (d >= 0 && walk_component_[at(w)] >= 0 &&
            components_[at(walk_component_[at(w)])].exterior_cycle != w)
            slot_walk_[at(domains_[at(d)].cycle_end++)] = w; // the domain's own walk
    }
    for (const FlowComponent& comp : components_)
        if (comp.container >= 0)
            slot_walk_[at(domains_[at(comp.container)].cycle_end++)] = comp.exterior_cycle;
    Index exterior = exterior_cycle_begin_;
    for (const FlowComponent& comp : components_)
        if (comp.container < 0)
            slot_walk_[at(exterior++)] = comp.exterior_cycle;
    // Map each component's exterior cycle from a walk id to a slot id.
    cycles_.resize(at(walks));
    corners_.resize(walk_.size());
    corner_particle_.resize(walk_.size());
    Index corner = 0;
    for (Index s = 0; s < walks; ++s) {
        const Index w = slot_walk_[at(s)];
        const Index b = walk_begin_[at(w)];
        const Index end = walk_begin_[at(w) + 1];
        cycles_[at(s)] = FlowCycle{corner, corner + (end - b)};
        for (Index q = b; q < end; ++q) {
            const Index h = walk_[at(q)];
            const Index before = walk_[at(q > b ? q - 1 : end - 1)];
            corner_particle_[at(corner)] = origin(h);
            corners_[at(corner++)] = FlowCorner{origin(h), target(h), origin(before), h >> 1};
        }
    }
    for (FlowDomain& d : domains_) {
        d.corner_begin = cycles_[at(d.cycle_begin)].corner_begin;
        d.corner_end = cycles_[at(d.cycle_end - 1)].corner_end;
    }
    // From here on components refer to their exterior cycle by its slot in cycles_.
    marker_.assign(at(walks), -1);
    for (Index s = 0; s < walks; ++s)
        marker_[at(slot_walk_[at(s)])] = s;
    for (FlowComponent& comp : components_)
        comp.exterior_cycle = marker_[at(comp.exterior_cycle)];
}

// The +s side of channel k is left of i -> j (half-edge 2k), the -s side left of
// j -> i. A side on the outer walk of a top-level component is the specimen side
// nearest to the channel's midpoint.
void FlowNetwork::assign_channel_sides(std::span<const Vec2> position) {
    for (std::size_t k = 0; k < channels_.size(); ++k) {
        FlowChannel& c = channels_[k];
        const Index plus = walk_domain_[at(cycle_of_[2 * k])];
        const Index minus = walk_domain_[at(cycle_of_[2 * k + 1])];
        Index outside = 0;
        if (plus < 0 || minus < 0) {
            const Vec2 mid = 0.5 * (position[at(c.i)] + position[at(c.j)]);
            outside = boundary_code(nearest_side(mid, width_, height_));
            ++statistics_.boundary_channels;
        }
        c.plus_side = plus >= 0 ? plus : outside;
        c.minus_side = minus >= 0 ? minus : outside;
        if (c.plus_side == c.minus_side)
            ++statistics_.no_flow_channels;
    }
}

void FlowNetwork::index_particle_corners() {
    particle_corner_begin_.assign(at(particle_count_) + 1, 0);
    for (const FlowCorner& c : corners_)
        ++particle_corner_begin_[at(c.particle) + 1];
    for (Index v = 0; v < particle_count_; ++v)
        particle_corner_begin_[at(v) + 1] += particle_corner_begin_[at(v)];
    particle_corner_.resize(corners_.size());
    cursor_.assign(particle_corner_begin_.begin(), particle_corner_begin_.end() - 1);
    for (std::size_t q = 0; q < corners_.size(); ++q)
        particle_corner_[at(cursor_[at(corners_[q].particle)]++)] = static_cast<Index>(q);
}

// The borehole's centre is the centroid of the ring; its domain is the one that
// contains it, intact when bounded by exactly the ring particles, each once.
void FlowNetwork::find_borehole(const FlowNetworkInput& input) {
    borehole_domain_ = -1;
    borehole_intact_ = false;
    if (input.borehole_ring.empty())
        return;
    Vec2 centre{};
    for (const Index v : input.borehole_ring) {
        if (v < 0 || v >= particle_count_)
            reject("borehole ring particle " + std::to_string(v) + " out of range");
        centre += input.position[at(v)];
    }
    centre = centre / static_cast<double>(input.borehole_ring.size());
    borehole_domain_ = locate(centre, input.position);
    if (borehole_domain_ < 0)
        return;
    const FlowDomain& d = domains_[at(borehole_domain_)];
    if (d.cycle_end - d.cycle_begin != 1 ||
        d.corner_end - d.corner_begin != static_cast<Index>(input.borehole_ring.size()))
        return;
    marker_.assign(at(particle_count_), 0);
    for (const Index v : input.borehole_ring)
        marker_[at(v)] = 1;
    for (const FlowCorner& c : corners(borehole_domain_)) {
        if (marker_[at(c.particle)] != 1)
            return;
        marker_[at(c.particle)] = 2; // each ring particle once
    }
    borehole_intact_ = true;
}

// Each domain's sum runs in a fixed order on one thread: the same areas for any
// thread count.
void FlowNetwork::update_areas(std::span<const Vec2> position) {
    const Index count = domain_count();
#pragma omp parallel for schedule(static) if (count >= min_parallel_domains)
    for (Index d = 0; d < count; ++d)
        domains_[at(d)].area = polygon_area(d, position);
}

std::span<const FlowCorner> FlowNetwork::corners(std::int32_t domain) const {
    const FlowDomain& d = domains_[at(domain)];
    return std::span<const FlowCorner>(corners_).subspan(at(d.corner_begin),
                                                         at(d.corner_end - d.corner_begin));
}

std::span<const FlowCycle> FlowNetwork::cycles(std::int32_t domain) const {
    const FlowDomain& d = domains_[at(domain)];
    return std::span<const FlowCycle>(cycles_).subspan(at(d.cycle_begin),
                                                       at(d.cycle_end - d.cycle_begin));
}

std::span<const FlowCorner> FlowNetwork::cycle_corners(const FlowCycle& cycle) const {
    return std::span<const FlowCorner>(corners_).subspan(at(cycle.corner_begin),
                                                         at(cycle.corner_end - cycle.corner_begin));
}

std::span<const FlowCycle> FlowNetwork::exterior_cycles() const {
    return std::span<const FlowCycle>(cycles_).subspan(at(exterior_cycle_begin_));
}

std::span<const std::int32_t> FlowNetwork::particle_corners(std::int32_t particle) const {
    const Index b = particle_corner_begin_[at(particle)];
    return std::span<const Index>(particle_corner_)
        .subspan(at(b), at(particle_corner_begin_[at(particle) + 1] - b));
}

std::int32_t FlowNetwork::find_channel(std::int32_t i, std::int32_t j) const {
    if (i < 0 || i >= particle_count_)
        return -1;
    for (Index s = out_begin_[at(i)]; s < out_begin_[at(i) + 1]; ++s)
        if (target(out_[at(s)]) == j)
            return out_[at(s)] >> 1;
    return -1;
}

std::int32_t FlowNetwork::left_of(std::int32_t halfedge) const {
    const FlowChannel& c = channels_[at(halfedge >> 1)];
    return (halfedge & 1) == 0 ? c.plus_side : c.minus_side;
}

bool FlowNetwork::has_channels(std::int32_t particle) const {
    return particle >= 0 && particle < particle_count_ &&
           out_begin_[at(particle) + 1] > out_begin_[at(particle)];
}

// The corner of `particle` whose arc contains `direction`: the wedge counter-
// clockwise from out[k] to out[k + 1] lies left of out[k]. Angles are taken at the
// given positions; the cyclic order is the one of the rebuild.
std::int32_t FlowNetwork::side_in_direction(std::int32_t particle, Vec2 direction,
                                            std::span<const Vec2> position) const {
    return left_of(halfedge_in_direction(particle, direction, position));
}

std::int32_t FlowNetwork::halfedge_in_direction(std::int32_t particle, Vec2 direction,
                                                std::span<const Vec2> position) const {
    const Index b = out_begin_[at(particle)];
    const Index end = out_begin_[at(particle) + 1];
    const Vec2 x = position[at(particle)];
    const double a = pseudo_angle(direction);
    for (Index s = b; s < end; ++s) {
        const Index h = out_[at(s)];
        const Index g = out_[at(s + 1 < end ? s + 1 : b)];
        const double from = pseudo_angle(position[at(target(h))] - x);
        const double to = pseudo_angle(position[at(target(g))] - x);
        const double wedge = h == g ? 4.0 : pseudo_turn(from, to);
        const double turn = pseudo_turn(from, a);
        if (turn > 0.0 && turn < wedge)
            return h;
    }
    return out_[at(b)];
}

int FlowNetwork::winding_number(const FlowCycle& cycle, Vec2 point,
                                std::span<const Vec2> position) const {
    int winding = 0;
    for (Index q = cycle.corner_begin; q < cycle.corner_end; ++q) {
        const FlowCorner& c = corners_[at(q)];
        const Vec2 a = position[at(c.particle)];
        const Vec2 b = position[at(c.next)];
        if (a.y <= point.y) {
            if (b.y > point.y && cross(b - a, point - a) > 0.0)
                ++winding;
        } else if (b.y <= point.y && cross(b - a, point - a) < 0.0) {
            --winding;
        }
    }
    return winding;
}

std::int32_t FlowNetwork::locate(Vec2 point, std::span<const Vec2> position) const {
    for (Index d = 0; d < domain_count(); ++d) {
        int winding = 0;
        for (const FlowCycle& cycle : cycles(d))
            winding += winding_number(cycle, point, position);
        if (winding != 0)
            return d;
    }
    return -1;
}

double domain_solid_area(const FlowNetwork& network, std::int32_t domain,
                         std::span<const Vec2> position, std::span<const double> radius) {
    double area = 0.0;
    for (const FlowCorner& c : network.corners(domain)) {
        const CornerDirections e = corner_directions(c, position);
        const double r = radius[at(c.particle)];
        area += 0.5 * r * r * arc_angle(e.e_a, e.e_b);
    }
    return area;
}

// Two segments no longer than L cross only if their midpoints are closer than L:
// bucket the midpoints in cells of side L and test the 3 x 3 block around each.
std::vector<std::pair<std::int32_t, std::int32_t>>
find_crossing_channels(std::span<const Vec2> position, std::span<const ParticlePair> adjoining) {
    std::vector<std::pair<std::int32_t, std::int32_t>> crossings;
    const std::size_t e = adjoining.size();
    if (e < 2)
        return crossings;
    double length = 0.0;
    Vec2 lo = position[at(adjoining[0].first)], hi = lo;
    std::vector<Vec2> mid(e);
    for (std::size_t k = 0; k < e; ++k) {
        const Vec2 a = position[at(adjoining[k].first)];
        const Vec2 b = position[at(adjoining[k].second)];
        length = std::max(length, norm(b - a));
        mid[k] = 0.5 * (a + b);
        lo.x = std::min(lo.x, mid[k].x);
        lo.y = std::min(lo.y, mid[k].y);
        hi.x = std::max(hi.x, mid[k].x);
        hi.y = std::max(hi.y, mid[k].y);
    }
    if (!(length > 0.0))
        return crossings;
    // At most about 1024 x 1024 cells, whatever the spread of the channels.
    const double cell = std::max(length, std::max(hi.x - lo.x, hi.y - lo.y) / 1024.0);
    const auto nx = static_cast<Index>(std::floor((hi.x - lo.x) / cell)) + 1;
    const auto ny = static_cast<Index>(std::floor((hi.y - lo.y) / cell)) + 1;
    auto cell_of = [&](Vec2 p, Index& cx, Index& cy) {
        cx = std::min(nx - 1, static_cast<Index>((p.x - lo.x) / cell));
        cy = std::min(ny - 1, static_cast<Index>((p.y - lo.y) / cell));
    };
    std::vector<Index> start(at(nx) * at(ny) + 1, 0);
    std::vector<Index> home(e);
    for (std::size_t k = 0; k < e; ++k) {
        Index cx = 0, cy = 0;
        cell_of(mid[k], cx, cy);
        home[k] = cy * nx + cx;
        ++start[at(home[k]) + 1];
    }
    for (std::size_t c = 0; c + 1 < start.size(); ++c)
        start[c + 1] += start[c];
    std::vector<Index> members(e);
    std::vector<Index> cursor(start.begin(), start.end() - 1);
    for (std::size_t k = 0; k < e; ++k)
        members[at(cursor[at(home[k])]++)] = static_cast<Index>(k);
    for (std::size_t k = 0; k < e; ++k) {
        const auto [a, b] = adjoining[k];
        const Index cx = home[k] % nx;
        const Index cy = home[k] / nx;
        for (Index y = std::max(0, cy - 1); y <= std::min(ny - 1, cy + 1); ++y)
            for (Index x = std::max(0, cx - 1); x <= std::min(nx - 1, cx + 1); ++x)
                for (Index q = start[at(y * nx + x)]; q < start[at(y * nx + x) + 1]; ++q) {
                    const Index m = members[at(q)];
                    if (m <= static_cast<Index>(k))
                        continue;
                    const auto [c, d] = adjoining[at(m)];
                    if (c == a || c == b || d == a || d == b)
                        continue;
                    if (segments_cross(position[at(a)], position[at(b)], position[at(c)],
                                       position[at(d)]))
                        crossings.emplace_back(static_cast<Index>(k), m);
                }
    }
    std::sort(crossings.begin(), crossings.end());
    return crossings;
}

} // namespace hfdem
