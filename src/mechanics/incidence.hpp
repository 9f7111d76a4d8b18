#pragma once

#include "mechanics/pair_force.hpp"

#include <cstdint>
#include <vector>

namespace hfdem {

// For every particle, the interactions it takes part in, in a fixed order (CSR).
// Gathering forces particle by particle through this table makes every sum run in
// the same order whatever the number of threads: results are bit-identical.
// Particle p's entries are [offsets[p], split[p]), the interactions in which it is j,
// then [split[p], offsets[p + 1]), those in which it is i, each part in increasing
// interaction order. The gather then runs two plain loops (one sign each) instead of
// testing the side of every entry. For a list sorted by i with i < j (the bonds) this
// is simply the interactions in increasing order.
struct Incidence {
    std::vector<std::int32_t> offsets; // size particles + 1
    std::vector<std::int32_t> split;   // size particles
    std::vector<std::int32_t> entries; // interaction indices
    std::vector<std::int32_t> cursor;  // scratch of build(), kept for its storage

    // Builds the table for pairs (first[k], second[k]); reuses the storage.
    template <class PairRange> void build(std::size_t particle_count, const PairRange& pairs);
};

// Adds particle p's interactions to (force, moment) in the table's order: those where it
// is j (+force_on_j, moment_j), then those where it is i (-force_on_j, moment_i).
inline void add_incident_forces(const Incidence& table, const PairForce* __restrict forces,
                                std::size_t p, Vec2& force, double& moment) {
    const std::int32_t* __restrict entries = table.entries.data();
    const std::int32_t begin = table.offsets[p];
    const std::int32_t middle = table.split[p];
    const std::int32_t end = table.offsets[p + 1];
    for (std::int32_t q = begin; q < middle; ++q) { // p is j
        const PairForce& f = forces[entries[q]];
        force += f.force_on_j;
        moment += f.moment_j;
    }
    for (std::int32_t q = middle; q < end; ++q) { // p is i
        const PairForce& f = forces[entries[q]];
        force -= f.force_on_j;
        moment += f.moment_i;
    }
}

template <class PairRange>
void Incidence::build(std::size_t particle_count, const PairRange& pairs) {
    offsets.assign(particle_count + 1, 0);
    split.assign(particle_count, 0); // first the number of entries as j
    for (const auto& p : pairs) {
        ++offsets[p.i + 1];
        ++offsets[p.j + 1];
        ++split[p.j];
    }
    for (std::size_t k = 0; k < particle_count; ++k) {
        offsets[k + 1] += offsets[k];
        split[k] += offsets[k];
    }
    entries.resize(static_cast<std::size_t>(offsets[particle_count]));
    // cursor[2p]: the next slot as j, cursor[2p + 1]: the next slot as i.
    cursor.resize(2 * particle_count);
    for (std::size_t k = 0; k < particle_count; ++k) {
        cursor[2 * k] = offsets[k];
        cursor[2 * k + 1] = split[k];
    }
    std::int32_t index = 0;
    for (const auto& p : pairs) {
        entries[static_cast<std::size_t>(cursor[2 * static_cast<std::size_t>(p.j)]++)] = index;
        entries[static_cast<std::size_t>(cursor[2 * static_cast<std::size_t>(p.i) + 1]++)] = index;
        ++index;
    }
}

} // namespace hfdem
