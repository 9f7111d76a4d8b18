#pragma once

#include "core/vec2.hpp"

#include <cstdint>
#include <utility>
#include <vector>

namespace hfdem {

// A uniform cell grid over the particles, used to find all pairs closer than
// r_i + r_j + skin without the O(N^2) search.
class NeighbourGrid {
  public:
    // Pairs (i < j) with gap d - r_i - r_j < skin, sorted by (i, j).
    void find_pairs(const std::vector<Vec2>& position, const std::vector<double>& radius,
                    double skin, std::vector<std::pair<std::int32_t, std::int32_t>>& pairs);

  private:
    std::vector<std::int32_t> cell_start_;
    std::vector<std::int32_t> cell_particles_;
    std::vector<std::int32_t> particle_cell_;
    // Scratch of find_pairs, kept so that a rebuild reuses its storage.
    std::vector<std::int32_t> cursor_;
    std::vector<std::int32_t> partners_;
};

// The O(N^2) oracle for the grid (tests).
std::vector<std::pair<std::int32_t, std::int32_t>>
brute_force_pairs(const std::vector<Vec2>& position, const std::vector<double>& radius,
                  double skin);

} // namespace hfdem
