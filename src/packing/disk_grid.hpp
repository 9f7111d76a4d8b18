#pragma once

#include "core/vec2.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <vector>

namespace hfdem {

// A uniform cell grid over a fixed box for the packing's overlap queries. Disks are
// only ever added (the packing never moves or removes one), so each cell is a plain
// list of disk ids in insertion order, which keeps every query deterministic.
class DiskGrid {
  public:
    DiskGrid(Vec2 lower, Vec2 upper, double cell_size)
        : lower_(lower), cell_(cell_size),
          nx_(std::max(1, static_cast<int>(std::ceil((upper.x - lower.x) / cell_size)))),
          ny_(std::max(1, static_cast<int>(std::ceil((upper.y - lower.y) / cell_size)))),
          cells_(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_)) {
        if (!(cell_size > 0.0))
            throw std::invalid_argument("DiskGrid: cell size must be positive");
    }

    void insert(int id, Vec2 centre) { cells_[cell_of(centre)].push_back(id); }

    // Calls visit(id) for every disk whose centre lies in a cell that overlaps the
    // square [p - reach, p + reach]; visit returns false to stop early. Returns
    // false when stopped early.
    template <class Visit> bool visit_near(Vec2 p, double reach, Visit&& visit) const {
        const int i0 = clamp_x(std::floor((p.x - reach - lower_.x) / cell_));
        const int i1 = clamp_x(std::floor((p.x + reach - lower_.x) / cell_));
        const int j0 = clamp_y(std::floor((p.y - reach - lower_.y) / cell_));
        const int j1 = clamp_y(std::floor((p.y + reach - lower_.y) / cell_));
        for (int j = j0; j <= j1; ++j)
            for (int i = i0; i <= i1; ++i)
                for (const int id : cells_[index(i, j)])
                    if (!visit(id))
                        return false;
        return true;
    }

  private:
    int clamp_x(double i) const { return static_cast<int>(std::clamp(i, 0.0, nx_ - 1.0)); }
    int clamp_y(double j) const { return static_cast<int>(std::clamp(j, 0.0, ny_ - 1.0)); }
    std::size_t index(int i, int j) const {
        return static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) +
               static_cast<std::size_t>(i);
    }
    std::size_t cell_of(Vec2 p) const {
        return index(clamp_x(std::floor((p.x - lower_.x) / cell_)),
                     clamp_y(std::floor((p.y - lower_.y) / cell_)));
    }

    Vec2 lower_;
    double cell_;
    int nx_;
    int ny_;
    std::vector<std::vector<int>> cells_;
};

} // namespace hfdem
