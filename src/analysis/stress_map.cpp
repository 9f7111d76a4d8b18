#include "analysis/stress_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace hfdem {

std::size_t StressMap::valid_count() const {
    return static_cast<std::size_t>(std::count_if(points.begin(), points.end(),
                                                  [](const StressMapPoint& p) { return p.valid; }));
}

StressInterpolator::StressInterpolator(std::span<const Vec2> position,
                                       std::span<const double> radius,
                                       std::span<const StressTensor> stress,
                                       const IdwParameters& parameters)
    : power_(parameters.power) {
    const std::size_t n = position.size();
    if (radius.size() != n || stress.size() != n)
        throw std::invalid_argument("stress map: " + std::to_string(n) + " positions, " +
                                    std::to_string(radius.size()) + " radii and " +
                                    std::to_string(stress.size()) + " stresses");
    if (!(std::isfinite(parameters.radius_factor) && parameters.radius_factor > 0.0 &&
          std::isfinite(parameters.power) && parameters.power >= 0.0))
        throw std::invalid_argument("stress map: radius_factor must be > 0 and power >= 0");
    if (n == 0)
        return; // no particles: every point is invalid
    double r_max = 0.0;
    Vec2 hi = position[0];
    lo_ = position[0];
    for (std::size_t k = 0; k < n; ++k) {
        if (!(std::isfinite(position[k].x) && std::isfinite(position[k].y)))
            throw std::invalid_argument("stress map: particle " + std::to_string(k) +
                                        " has a position that is not finite");
        r_max = std::max(r_max, radius[k]);
        lo_.x = std::min(lo_.x, position[k].x);
        lo_.y = std::min(lo_.y, position[k].y);
        hi.x = std::max(hi.x, position[k].x);
        hi.y = std::max(hi.y, position[k].y);
    }
    radius_ = parameters.radius_factor * r_max;
    if (!(std::isfinite(radius_) && radius_ > 0.0))
        throw std::invalid_argument("stress map: the largest radius must be finite and > 0");
    // Cells at least as wide as the radius, so the 3 x 3 cells around a point hold every
    // particle within the radius; wider when a stray particle would make the grid huge.
    double cell = radius_;
    const double max_cells = 4.0 * static_cast<double>(n) + 1024.0;
    const auto cells_along = [&](double extent) { return std::floor(extent / cell) + 1.0; };
    while (cells_along(hi.x - lo_.x) * cells_along(hi.y - lo_.y) > max_cells)
        cell *= 2.0;
    cell_ = cell;
    cells_x_ = static_cast<std::int32_t>(cells_along(hi.x - lo_.x));
    cells_y_ = static_cast<std::int32_t>(cells_along(hi.y - lo_.y));
    const auto cells = static_cast<std::size_t>(cells_x_) * static_cast<std::size_t>(cells_y_);
    std::vector<std::int32_t> cell_of(n);
    cell_start_.assign(cells + 1, 0);
    for (std::size_t k = 0; k < n; ++k) {
        const auto cx =
            std::min(cells_x_ - 1, static_cast<std::int32_t>((position[k].x - lo_.x) / cell_));
        const auto cy =
            std::min(cells_y_ - 1, static_cast<std::int32_t>((position[k].y - lo_.y) / cell_));
        cell_of[k] = cy * cells_x_ + cx;
        ++cell_start_[static_cast<std::size_t>(cell_of[k]) + 1];
    }
    for (std::size_t c = 0; c < cells; ++c)
        cell_start_[c + 1] += cell_start_[c];
    // Sorted by cell, in particle order within a cell: a fixed summation order.
    position_.resize(n);
    stress_.resize(n);
    std::vector<std::int32_t> cursor(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t k = 0; k < n; ++k) {
        const auto slot = static_cast<std::size_t>(cursor[static_cast<std::size_t>(cell_of[k])]++);
        position_[slot] = position[k];
        stress_[slot] = stress[k];
    }
}

StressMapPoint StressInterpolator::at(Vec2 p) const {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    StressMapPoint out;
    out.stress = {nan, nan, nan};
    out.principal = {nan, nan, nan};
    if (position_.empty() || !(std::isfinite(p.x) && std::isfinite(p.y)))
        return out;
    // The block of cells around p, clamped to the grid (in doubles first: p may lie far
    // outside it).
    const double fx = std::floor((p.x - lo_.x) / cell_);
    const double fy = std::floor((p.y - lo_.y) / cell_);
    const double last_x = cells_x_ - 1, last_y = cells_y_ - 1;
    if (fx + 1.0 < 0.0 || fy + 1.0 < 0.0 || fx - 1.0 > last_x || fy - 1.0 > last_y)
        return out;
    const auto x0 = static_cast<std::int32_t>(std::max(0.0, fx - 1.0));
    const auto x1 = static_cast<std::int32_t>(std::min(last_x, fx + 1.0));
    const auto y0 = static_cast<std::int32_t>(std::max(0.0, fy - 1.0));
    const auto y1 = static_cast<std::int32_t>(std::min(last_y, fy + 1.0));
    const double r2 = radius_ * radius_;
    const auto for_each_near = [&](auto&& visit) {
        for (std::int32_t cy = y0; cy <= y1; ++cy) {
            const auto row = static_cast<std::size_t>(cy) * static_cast<std::size_t>(cells_x_);
            const auto begin =
                static_cast<std::size_t>(cell_start_[row + static_cast<std::size_t>(x0)]);
            const auto end =
                static_cast<std::size_t>(cell_start_[row + static_cast<std::size_t>(x1) + 1]);
            for (std::size_t k = begin; k < end; ++k) {
                const double d2 = norm_squared(position_[k] - p);
                if (d2 <= r2)
                    visit(k, d2);
            }
        }
    };
    // Pass 1: the nearest distance. Pass 2: weights (d_min / d_i)^m, equal to d_i^-m up to
    // a common factor (E22 unchanged) but free of overflow; d_min = 0 is the limit d -> 0.
    double d2_min = std::numeric_limits<double>::infinity();
    std::int32_t count = 0;
    for_each_near([&](std::size_t, double d2) {
        d2_min = std::min(d2_min, d2);
        ++count;
    });
    if (count == 0)
        return out;
    const double d_min = std::sqrt(d2_min);
    double weight_sum = 0.0;
    StressTensor sum;
    for_each_near([&](std::size_t k, double d2) {
        double w;
        if (d_min == 0.0)
            w = d2 == 0.0 ? 1.0 : 0.0;
        else if (power_ == 1.0)
            w = d_min / std::sqrt(d2);
        else
            w = std::pow(d_min / std::sqrt(d2), power_);
        weight_sum += w;
        sum.sxx += w * stress_[k].sxx;
        sum.syy += w * stress_[k].syy;
        sum.sxy += w * stress_[k].sxy;
    });
    out.valid = true;
    out.particles = count;
    out.stress = {sum.sxx / weight_sum, sum.syy / weight_sum, sum.sxy / weight_sum};
    out.principal = principal_stresses(out.stress);
    return out;
}

StressMap stress_map(std::span<const Vec2> position, std::span<const double> radius,
                     std::span<const StressTensor> stress, const MapGrid& grid,
                     const IdwParameters& parameters) {
    if (!(std::isfinite(grid.spacing) && grid.spacing > 0.0) || grid.nx < 0 || grid.ny < 0)
        throw std::invalid_argument("stress map: the grid needs spacing > 0 and nx, ny >= 0");
    const StressInterpolator interpolator(position, radius, stress, parameters);
    StressMap map;
    map.grid = grid;
    map.radius = interpolator.radius();
    map.power = interpolator.power();
    map.points.resize(static_cast<std::size_t>(grid.nx) * static_cast<std::size_t>(grid.ny));
    // Each point is computed on its own, in a fixed order: any thread count gives the same
    // map. Small maps run on one thread (a parallel region would cost more than it saves).
    constexpr std::size_t parallel_min_points = 4096;
    const bool parallel = map.points.size() >= parallel_min_points;
#pragma omp parallel for schedule(static) if (parallel)
    for (std::int32_t iy = 0; iy < grid.ny; ++iy)
        for (std::int32_t ix = 0; ix < grid.nx; ++ix)
            map.points[map.index(ix, iy)] = interpolator.at(grid.point(ix, iy));
    return map;
}

} // namespace hfdem
