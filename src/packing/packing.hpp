#pragma once

#include <cstdint>
#include <vector>

#include "core/vec2.hpp"

namespace hfdem {

// The outline of a specimen. Rectangles span [0, width] x [0, height]; a disc of
// diameter `diameter` is centred at (diameter/2, diameter/2). An optional circular
// borehole sits at the centre of either.
struct SpecimenShape {
    enum class Outline { rectangle, disc };
    Outline outline = Outline::rectangle;
    double width = 0.2;             // m (rectangle)
    double height = 0.2;            // m (rectangle)
    double diameter = 0.0;          // m (disc)
    double borehole_diameter = 0.0; // m, 0 = no borehole; the inner envelope of the ring
    Vec2 centre() const;
};

struct PackingParameters {
    SpecimenShape shape;
    double radius_min = 0.5e-3; // m
    double radius_max = 2.5e-3; // m
    std::uint64_t seed = 1;
    // Two disks "touch" (and are bonded later) when their gap is below this, m.
    double contact_tolerance = 1e-9;
};

// Where a particle came from in the recipe of spec section 7.
enum class PackingRole : std::uint8_t { edge = 0, borehole_ring = 1, interior = 2 };

struct Packing {
    std::vector<Vec2> centres;
    std::vector<double> radii;
    std::vector<PackingRole> roles;
    // Porosity of the specimen: 1 - (disk area) / (outline area - borehole area).
    double porosity = 0.0;
    double borehole_ring_radius = 0.0; // radius of the ring's equal disks (0: no borehole)
};

// Constructive packing of spec section 7: deterministic for a seed.
Packing pack_specimen(const PackingParameters& parameters);

} // namespace hfdem
