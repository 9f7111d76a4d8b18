#pragma once

// The geometry of one domain corner (spec section 9, E19): the arc of a corner
// particle that lies inside the domain, from the network's corner record and the
// current positions.

#include "core/constants.hpp"
#include "core/vec2.hpp"
#include "fluid/flow_network.hpp"

#include <cmath>
#include <span>

namespace hfdem {

// The arc inside the domain runs counter-clockwise from e_a to e_b.
struct CornerDirections {
    Vec2 e_a; // towards the next particle of the walk
    Vec2 e_b; // towards the previous particle of the walk
};

inline CornerDirections corner_directions(const FlowCorner& corner,
                                          std::span<const Vec2> position) {
    const Vec2 x = position[static_cast<std::size_t>(corner.particle)];
    const Vec2 a = position[static_cast<std::size_t>(corner.next)] - x;
    const Vec2 b = position[static_cast<std::size_t>(corner.prev)] - x;
    return {a / norm(a), b / norm(b)};
}

// E19 per unit P r t: the integral of -u(theta) over the arc from e_a to e_b,
// R(e_a - e_b) with R(x, y) = (y, -x). Zero for a full turn (e_a == e_b).
constexpr Vec2 arc_pressure_direction(Vec2 e_a, Vec2 e_b) {
    const Vec2 d = e_a - e_b;
    return {d.y, -d.x};
}

// The arc's counter-clockwise angle from e_a to e_b, in (0, 2 pi]; a full turn for
// a dangling end (e_a == e_b).
inline double arc_angle(Vec2 e_a, Vec2 e_b) {
    const double a = std::atan2(cross(e_a, e_b), dot(e_a, e_b));
    return a > 0.0 ? a : a + 2.0 * pi;
}

} // namespace hfdem
