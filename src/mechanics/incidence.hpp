#pragma once

#include <cstdint>
#include <vector>

namespace hfdem {

// For every particle, the interactions it takes part in, in a fixed order (CSR).
// Gathering forces particle by particle through this table makes every sum run in
// the same order whatever the number of threads: results are bit-identical.
struct Incidence {
    std::vector<std::int32_t> offsets; // size particles + 1
    // entry = 2 * interaction + side, side 0 when the particle is i, 1 when it is j
    std::vector<std::int32_t> entries;
    std::vector<std::int32_t> cursor; // scratch of build(), kept for its storage

    // Builds the table for pairs (first[k], second[k]); reuses the storage.
    template <class PairRange> void build(std::size_t particle_count, const PairRange& pairs);
};

template <class PairRange>
void Incidence::build(std::size_t particle_count, const PairRange& pairs) {
    offsets.assign(particle_count + 1, 0);
    for (const auto& p : pairs) {
        ++offsets[p.i + 1];
        ++offsets[p.j + 1];
    }
    for (std::size_t k = 0; k < particle_count; ++k)
        offsets[k + 1] += offsets[k];
    entries.resize(static_cast<std::size_t>(offsets[particle_count]));
    cursor.assign(offsets.begin(), offsets.end() - 1);
    std::int32_t index = 0;
    for (const auto& p : pairs) {
        entries[static_cast<std::size_t>(cursor[p.i]++)] = 2 * index;
        entries[static_cast<std::size_t>(cursor[p.j]++)] = 2 * index + 1;
        ++index;
    }
}

} // namespace hfdem
