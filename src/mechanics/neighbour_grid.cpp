#include "mechanics/neighbour_grid.hpp"

#include <algorithm>
#include <cmath>

namespace hfdem {

void NeighbourGrid::find_pairs(const std::vector<Vec2>& position, const std::vector<double>& radius,
                               double skin,
                               std::vector<std::pair<std::int32_t, std::int32_t>>& pairs) {
    pairs.clear();
    const std::size_t n = position.size();
    if (n < 2)
        return;
    Vec2 lo = position[0], hi = position[0];
    double r_max = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
        lo.x = std::min(lo.x, position[k].x);
        lo.y = std::min(lo.y, position[k].y);
        hi.x = std::max(hi.x, position[k].x);
        hi.y = std::max(hi.y, position[k].y);
        r_max = std::max(r_max, radius[k]);
    }
    // A cell at least as wide as the largest possible interaction distance, so only
    // the 3 x 3 block of cells around a particle can hold its partners.
    const double cell = 2.0 * r_max + skin;
    const auto nx = static_cast<std::int32_t>(std::floor((hi.x - lo.x) / cell)) + 1;
    const auto ny = static_cast<std::int32_t>(std::floor((hi.y - lo.y) / cell)) + 1;
    const auto cells = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
    cell_start_.assign(cells + 1, 0);
    particle_cell_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        const auto cx = static_cast<std::int32_t>((position[k].x - lo.x) / cell);
        const auto cy = static_cast<std::int32_t>((position[k].y - lo.y) / cell);
        particle_cell_[k] = cy * nx + cx;
        ++cell_start_[static_cast<std::size_t>(particle_cell_[k]) + 1];
    }
    for (std::size_t c = 0; c < cells; ++c)
        cell_start_[c + 1] += cell_start_[c];
    cell_particles_.resize(n);
    cursor_.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t k = 0; k < n; ++k)
        cell_particles_[static_cast<std::size_t>(cursor_[particle_cell_[k]]++)] =
            static_cast<std::int32_t>(k);
    std::vector<std::int32_t>& partners = partners_;
    for (std::size_t k = 0; k < n; ++k) {
        const std::int32_t cx = particle_cell_[k] % nx;
        const std::int32_t cy = particle_cell_[k] / nx;
        partners.clear();
        for (std::int32_t y = std::max(0, cy - 1); y <= std::min(ny - 1, cy + 1); ++y) {
            for (std::int32_t x = std::max(0, cx - 1); x <= std::min(nx - 1, cx + 1); ++x) {
                const auto c = static_cast<std::size_t>(y * nx + x);
                for (std::int32_t q = cell_start_[c]; q < cell_start_[c + 1]; ++q) {
                    const std::int32_t m = cell_particles_[static_cast<std::size_t>(q)];
                    if (m <= static_cast<std::int32_t>(k))
                        continue;
                    const double reach = radius[k] + radius[static_cast<std::size_t>(m)] + skin;
                    if (norm_squared(position[static_cast<std::size_t>(m)] - position[k]) <
                        reach * reach)
                        partners.push_back(m);
                }
            }
        }
        std::sort(partners.begin(), partners.end());
        for (std::int32_t m : partners)
            pairs.emplace_back(static_cast<std::int32_t>(k), m);
    }
}

std::vector<std::pair<std::int32_t, std::int32_t>>
brute_force_pairs(const std::vector<Vec2>& position, const std::vector<double>& radius,
                  double skin) {
    std::vector<std::pair<std::int32_t, std::int32_t>> pairs;
    const auto n = static_cast<std::int32_t>(position.size());
    for (std::int32_t i = 0; i < n; ++i)
        for (std::int32_t j = i + 1; j < n; ++j) {
            const double reach =
                radius[static_cast<std::size_t>(i)] + radius[static_cast<std::size_t>(j)] + skin;
            if (norm_squared(position[static_cast<std::size_t>(j)] -
                             position[static_cast<std::size_t>(i)]) < reach * reach)
                pairs.emplace_back(i, j);
        }
    return pairs;
}

} // namespace hfdem
