#pragma once

#include "core/vec2.hpp"

#include <cstdint>
#include <vector>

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

// The size of the borehole ring's disks (docs/packing.md, "Ring radius") [choice].
enum class BoreholeRingSize : std::uint8_t {
    mean_radius, // closest to (r_min + r_max) / 2: the ring looks like the rest of the rock
    min_radius,  // the smallest >= r_min: the finest ring, which resolves the hoop-stress
                 // gradient at the wall best
};

struct PackingParameters {
    SpecimenShape shape;
    BoreholeRingSize ring_size = BoreholeRingSize::mean_radius;
    double radius_min = 0.5e-3; // m
    double radius_max = 2.5e-3; // m
    std::uint64_t seed = 1;
    // Two disks "touch" (and are bonded later) when their gap is below this, m. 1e-6 mm
    // as the case loader reads it (the file's value / 1000: 2 ulps below the literal
    // 1e-9, which no file value reaches), so that a run's resolved case.toml, which
    // writes it as 1e-06 mm, loads back to the same case bit for bit.
    double contact_tolerance = 1e-6 / 1000.0;
};

// Where a particle came from in the recipe of spec section 7.
enum class PackingRole : std::uint8_t { edge = 0, borehole_ring = 1, interior = 2 };

// What the recipe did, for reports (docs/packing.md).
struct PackingStatistics {
    int interior_as_drawn = 0; // fill disks placed at their drawn radius
    int interior_shrunk = 0;   // fill disks placed at a smaller, max-fit radius
    int chains_closed = 0;     // edge chains whose last disk closes tangent to the next
    int chains_with_gap = 0;   // edge chains that end with a gap left to the fill
};

struct Packing {
    std::vector<Vec2> centres;
    std::vector<double> radii;
    std::vector<PackingRole> roles;
    // Porosity of the specimen: 1 - (disk area) / (outline area - borehole area).
    double porosity = 0.0;
    double borehole_ring_radius = 0.0; // radius of the ring's equal disks (0: no borehole)
    int borehole_ring_count = 0;       // number of disks in the ring (0: no borehole)
    PackingStatistics statistics;
};

// The borehole ring of spec section 7 step 2: `count` equal disks of `radius`
// whose centres lie on a circle of radius hole_radius + radius, so that the hole
// (radius hole_radius) is the ring's inner envelope and consecutive disks are
// exactly tangent: sin(pi / count) = radius / (hole_radius + radius). Of all
// counts >= 3, the one whose radius is closest to (radius_min + radius_max) / 2.
// Throws std::invalid_argument when that radius lies outside [radius_min, radius_max].
struct BoreholeRing {
    int count = 0;
    double radius = 0.0;
};
BoreholeRing choose_borehole_ring(double hole_radius, double radius_min, double radius_max,
                                  BoreholeRingSize size = BoreholeRingSize::mean_radius);

// Constructive packing of spec section 7 ("disk-first with max-fit", see
// docs/packing.md): deterministic for a seed. Throws std::invalid_argument on
// parameters that cannot give a specimen.
Packing pack_specimen(const PackingParameters& parameters);

} // namespace hfdem
