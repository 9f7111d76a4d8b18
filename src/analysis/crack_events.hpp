#pragma once

// Detectors of the crack catalogue (docs/long-runs.md): each reads the catalogue, which
// only grows, from where it stopped last time, and keeps its state as plain data.

#include "core/vec2.hpp"
#include "fracture/crack.hpp"

#include <cstddef>
#include <cstdint>
#include <optional>

namespace hfdem {

// The tensile and shear counts of the catalogue, brought up to date incrementally.
struct CrackCounts {
    std::int64_t tensile = 0;
    std::int64_t shear = 0;

    std::size_t counted() const { return static_cast<std::size_t>(tensile + shear); }
    void observe(const CrackCatalogue& cracks) {
        for (std::size_t k = counted(); k < cracks.size(); ++k)
            (cracks[k].mode == CrackMode::tensile ? tensile : shear)++;
    }
};

// The first crack after a moment (the start of injection): the catalogue's index of
// the first crack beyond the `catalogue_start` that existed then.
struct FirstCrack {
    std::size_t catalogue_start = 0;
    std::optional<std::size_t> index;

    // True once: at the first call that sees a crack past catalogue_start.
    bool observe(const CrackCatalogue& cracks) {
        if (index || cracks.size() <= catalogue_start)
            return false;
        index = catalogue_start;
        return true;
    }
};

// The first crack within `distance` of the rectangle [0, width] x [0, height] (the
// specimen outline): the run's "a crack reached the edge" stop.
struct CrackNearEdge {
    double width = 0.0;
    double height = 0.0;
    double distance = 0.0;
    std::size_t checked = 0; // cracks of the catalogue already looked at
    std::optional<std::size_t> index;

    bool near_edge(const Vec2& p) const {
        return p.x < distance || p.y < distance || p.x > width - distance ||
               p.y > height - distance;
    }
    // True once: at the first call that sees such a crack.
    bool observe(const CrackCatalogue& cracks) {
        if (index) {
            checked = cracks.size();
            return false;
        }
        for (; checked < cracks.size(); ++checked)
            if (near_edge(cracks[checked].position)) {
                index = checked;
                checked = cracks.size();
                return true;
            }
        return false;
    }
};

} // namespace hfdem
