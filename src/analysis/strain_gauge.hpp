#pragma once

// A strain gauge made of particles: the mean strain of a group of particles, from the
// least-squares affine fit of their displacements (docs/calibration-tests.md, "What is
// measured"). Analysis only: reads positions, changes nothing.

#include "core/vec2.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace hfdem {

// The small-strain tensor of a displacement field (extension positive).
struct GaugeStrain {
    double xx = 0.0;
    double yy = 0.0;
    double xy = 0.0; // the tensor's shear component, (du_x/dy + du_y/dx) / 2
    bool valid = false;
};

// The particles whose centres lie in the axis-aligned box [lo, hi] (bounds included),
// in index order.
std::vector<std::int32_t> particles_in_box(std::span<const Vec2> position, Vec2 lo, Vec2 hi);

// The strain of the affine field u(X) = u0 + G (X - Xc) that fits the displacements
// current - reference best in the least-squares sense (its symmetric part; the rotation
// is dropped): exact for a uniform strain. Not valid for fewer than three points or
// points on one line.
GaugeStrain gauge_strain(std::span<const Vec2> reference, std::span<const Vec2> current);

} // namespace hfdem
