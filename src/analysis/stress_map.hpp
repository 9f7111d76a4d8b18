#pragma once

// Stress maps (spec section 11, E22): inverse-distance weighting (Shepard) of the
// particle stresses (E21, analysis/particle_stress.hpp) onto points, then the principal
// stresses of the interpolated tensor. docs/stress-maps.md has the details.

#include "analysis/particle_stress.hpp"
#include "core/vec2.hpp"

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace hfdem {

// The two choices of E22, as named parameters.
struct IdwParameters {
    // Particles whose centre lies within radius_factor x r_max of the point enter its
    // average, r_max the largest radius of the particles given (spec: 4 r_max).
    double radius_factor = 4.0;
    double power = 1.0; // m: the weight of a particle at distance d is d^-m (spec: 1)
};

// The interpolated stress at one point. A point with no particle centre within the
// radius (inside the borehole, outside the specimen, in a wide crack) is NOT VALID: its
// stress and principal stresses are NaN and `valid` is false. Every caller must test
// `valid` (a writer skips the point, blanks it or writes its own fill value, and says so);
// NaN must never reach an output file unannounced.
struct StressMapPoint {
    bool valid = false;
    std::int32_t particles = 0; // how many particles entered the average (0 when invalid)
    StressTensor stress;        // Pa, compression positive (NaN when invalid)
    Principal principal;        // of `stress` (NaN when invalid)
};

// A regular grid of points: point (ix, iy) lies at origin + spacing (ix, iy), for
// 0 <= ix < nx, 0 <= iy < ny.
struct MapGrid {
    Vec2 origin;           // m
    double spacing = 1e-3; // m, the same along x and y
    std::int32_t nx = 0;
    std::int32_t ny = 0;
    Vec2 point(std::int32_t ix, std::int32_t iy) const {
        return {origin.x + spacing * ix, origin.y + spacing * iy};
    }
};

struct StressMap {
    MapGrid grid;
    double radius = 0.0;                // the neighbourhood radius used, m
    double power = 1.0;                 // the power m used
    std::vector<StressMapPoint> points; // row by row: index iy * nx + ix
    std::size_t index(std::int32_t ix, std::int32_t iy) const {
        return static_cast<std::size_t>(iy) * static_cast<std::size_t>(grid.nx) +
               static_cast<std::size_t>(ix);
    }
    const StressMapPoint& at(std::int32_t ix, std::int32_t iy) const {
        return points[index(ix, iy)];
    }
    std::size_t valid_count() const;
};

// E22 at any point, over a bucket grid of the particles (cells as wide as the radius, so
// a point looks at 3 x 3 cells). Copies what it needs; the spans may go away afterwards.
class StressInterpolator {
  public:
    // Throws std::invalid_argument when the spans differ in size, or the parameters are
    // not finite with radius_factor > 0 and power >= 0.
    StressInterpolator(std::span<const Vec2> position, std::span<const double> radius,
                       std::span<const StressTensor> stress, const IdwParameters& parameters = {});

    // Z(p) = sum_i Z_i d_i^-m / sum_i d_i^-m over the particles with d_i <= radius(), for
    // each component; a particle exactly at p gives its own value (the limit d -> 0).
    StressMapPoint at(Vec2 p) const;
    double radius() const { return radius_; }
    double power() const { return power_; }

  private:
    double radius_ = 0.0;
    double power_ = 1.0;
    double cell_ = 1.0; // cell width, >= radius_
    Vec2 lo_;
    std::int32_t cells_x_ = 0;
    std::int32_t cells_y_ = 0;
    std::vector<std::int32_t> cell_start_; // CSR over the cells, row by row
    std::vector<Vec2> position_;           // the particles sorted by cell
    std::vector<StressTensor> stress_;
};

// The map of E22 on a grid (the rows in parallel; the result does not depend on the
// thread count). Throws std::invalid_argument for spacing <= 0 or a negative nx / ny, and
// as the interpolator does.
StressMap stress_map(std::span<const Vec2> position, std::span<const double> radius,
                     std::span<const StressTensor> stress, const MapGrid& grid,
                     const IdwParameters& parameters = {});

} // namespace hfdem
