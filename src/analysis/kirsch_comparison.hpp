#pragma once

// The stress map (E22) against Kirsch's solution for a traction-free circular hole in an
// infinite plate under the far-field stresses (S_x, S_y): the comparison of
// docs/stress-maps.md, shared by the Kirsch validation test and the hydrofrac report.

#include "analysis/stress_map.hpp"
#include "core/vec2.hpp"

#include <span>
#include <vector>

namespace hfdem {

// The hole and the far field, compression positive (Kirsch is linear: the sign carries
// through).
struct KirschProblem {
    Vec2 centre;              // m
    double hole_radius = 0.0; // a, m
    double stress_x = 0.0;    // S_x, Pa
    double stress_y = 0.0;    // S_y, Pa
};

// Polar components of a stress tensor at angle theta from +x: sigma_r and sigma_theta.
struct PolarStress {
    double r = 0.0;
    double t = 0.0;
};

// Kirsch at distance r >= a from the centre, angle theta from +x.
PolarStress kirsch_stress(const KirschProblem& problem, double r, double theta);
// The polar components of a Cartesian tensor at angle theta.
PolarStress polar_components(const StressTensor& s, double theta);

// Which map points enter the comparison: sectors within half_angle of the x and y axes
// (both sides of the hole) and within radial_half_width x a of each radius in `radii`
// (multiples of a).
struct KirschSectors {
    std::vector<double> radii{2.0, 3.0, 4.0};
    double half_angle = 3.14159265358979323846 / 12.0; // rad (15 degrees)
    double radial_half_width = 0.25;                   // x a
};

// One sector: the means over its VALID map points of the map's and of Kirsch's polar
// components (invalid points are counted and left out).
struct KirschSector {
    double radius_factor = 0.0; // r / a
    bool y_axis = false;
    int points = 0;
    int invalid_points = 0;
    PolarStress map;
    PolarStress kirsch;
};

struct KirschComparison {
    std::vector<KirschSector> sectors;
    // sqrt(mean of the squared differences of the sector means, sigma_r and sigma_theta
    // of every sector with points), Pa; NaN when no sector has a valid point.
    double rms_error = 0.0;
    int values = 0; // how many differences entered rms_error
};

KirschComparison compare_with_kirsch(const StressMap& map, const KirschProblem& problem,
                                     const KirschSectors& sectors = {});

} // namespace hfdem
