#pragma once

#include "model/walls.hpp"

#include <array>
#include <cstdint>
#include <span>

namespace hfdem {

// The abstract domain graph the pressure update works on (spec section 8): domains
// 0..D-1 (the faces of the flow network) joined by channels. A channel joins two
// domains or a domain and the reservoir of one specimen side. It is described by its
// two end nodes: a node >= 0 is a domain, a node < 0 the reservoir of a side,
// reservoir_node(side) = -1 - side (the same codes as boundary_code() of
// flow_network.hpp: -1 left, -2 right, -3 bottom, -4 top). A channel whose two ends are the same
// domain (an edge with the same face on both sides) carries no flow.
inline constexpr int reservoir_node(WallSide side) {
    return -1 - static_cast<int>(side);
}
inline constexpr bool is_reservoir_node(int node) {
    return node < 0;
}
inline constexpr WallSide reservoir_side(int node) {
    return static_cast<WallSide>(-1 - node);
}

// A plain-array view of the graph: channel k joins node_a[k] and node_b[k].
struct DomainGraph {
    int domain_count = 0;
    std::span<const int> node_a;
    std::span<const int> node_b;
};

// The reservoir of one specimen side (spec section 8, outer boundary).
enum class FluidBoundaryKind : std::uint8_t {
    no_flow,        // sealed: its channels carry nothing
    fixed_pressure, // drained or pressurised: held at `pressure`
};
struct FluidBoundary {
    FluidBoundaryKind kind = FluidBoundaryKind::no_flow;
    double pressure = 0.0; // Pa, for fixed_pressure
};
// Indexed by WallSide (left, right, bottom, top).
using FluidBoundaries = std::array<FluidBoundary, 4>;

// The boundary of a reservoir node (is_reservoir_node(node)): open (fixed pressure) or
// sealed, and its pressure.
inline bool open_boundary(const FluidBoundaries& boundaries, int node) {
    return boundaries[static_cast<std::size_t>(reservoir_side(node))].kind ==
           FluidBoundaryKind::fixed_pressure;
}
inline double boundary_pressure(const FluidBoundaries& boundaries, int node) {
    return boundaries[static_cast<std::size_t>(reservoir_side(node))].pressure;
}

// A constant-rate source into one domain (spec section 10: the borehole).
struct Injection {
    int domain = -1;   // -1: none
    double rate = 0.0; // Q_in, m^3/s
};

} // namespace hfdem
