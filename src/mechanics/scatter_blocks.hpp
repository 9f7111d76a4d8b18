#pragma once

#include "mechanics/incidence.hpp"

#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

namespace hfdem {

// The fixed particle blocks of the fused bond loop (evaluate_pairs_scattered in
// mechanics/pair_loop.hpp): the loop adds each record's forces straight onto its
// particles, instead of writing them for a later per-particle gather, and still makes
// every particle's sum the one the gather through the Incidence table makes, term for
// term in the same order, so the results are the same bits as the gather's on any
// number of threads.
//
// Block b owns the particles [particle_offsets[b], particle_offsets[b + 1]) and the
// records [record_offsets[b], record_offsets[b + 1]); one thread runs a block, in
// record order, and writes only its own particles, so no two threads write one particle.
// A particle is summed in the loop ("clean") when all its records are its own block's
// and those where it is j come before those where it is i (then record order is the
// Incidence table's order: as j, then as i, each part increasing). Every other particle
// is a halo particle: its sum from the loop is incomplete or in another order, and the
// gather sums it again from the table (halo(b), the halo particles of block b). For
// records sorted by i with i < j (the bonds), cut where the records of a new i begin,
// every particle's records as i are its block's, the halo is the particles that a
// record of an earlier block reaches as j: a few rows of the packing at each cut.
//
// The records must be sorted by i for more than one block; an unsorted list gets one
// block (a serial loop, still exact). Either way every record's i is one of its block's
// particles (the fused loop relies on it).
struct ScatterBlocks {
    std::vector<std::int32_t> particle_offsets; // size blocks + 1
    std::vector<std::int32_t> record_offsets;   // size blocks + 1
    std::vector<std::int32_t> halo_offsets;     // size blocks + 1, into halo
    std::vector<std::int32_t> halo;             // halo particles, by block, increasing

    std::size_t block_count() const {
        return particle_offsets.empty() ? 0 : particle_offsets.size() - 1;
    }
    std::span<const std::int32_t> halo_of(std::size_t block) const {
        return std::span<const std::int32_t>(halo).subspan(
            static_cast<std::size_t>(halo_offsets[block]),
            static_cast<std::size_t>(halo_offsets[block + 1] - halo_offsets[block]));
    }

    // Cuts particle_count particles and the records into at most `blocks` blocks of
    // about equal record counts; `table` is the records' Incidence table. Reuses the
    // storage (no allocation once it has held as many entries).
    template <class Records>
    void build(std::size_t particle_count, const Records& records, const Incidence& table,
               std::size_t blocks);
};

template <class Records>
void ScatterBlocks::build(std::size_t particle_count, const Records& records,
                          const Incidence& table, std::size_t blocks) {
    const std::size_t count = records.size();
    bool sorted = true;
    for (std::size_t k = 1; k < count && sorted; ++k)
        sorted = records[k - 1].i <= records[k].i;
    if (!sorted || count == 0 || blocks < 1)
        blocks = 1;
    const auto n = static_cast<std::int32_t>(particle_count);
    particle_offsets.assign(blocks + 1, 0);
    record_offsets.assign(blocks + 1, 0);
    particle_offsets[blocks] = n;
    record_offsets[blocks] = static_cast<std::int32_t>(count);
    for (std::size_t b = 1; b < blocks; ++b) {
        // The cut: the particle of the record at b/blocks of the list; the block then
        // begins with that particle's first record as i.
        const std::size_t at = b * count / blocks;
        const std::int32_t first = std::max(records[at].i, particle_offsets[b - 1]);
        particle_offsets[b] = first;
        std::size_t r = static_cast<std::size_t>(record_offsets[b - 1]);
        while (r < count && records[r].i < first)
            ++r;
        record_offsets[b] = static_cast<std::int32_t>(r);
    }
    halo_offsets.assign(blocks + 1, 0);
    halo.clear();
    halo.reserve(particle_count); // at most every particle: no allocation after the first
    for (std::size_t b = 0; b < blocks; ++b) {
        const std::int32_t lo = record_offsets[b], hi = record_offsets[b + 1];
        for (std::int32_t p = particle_offsets[b]; p < particle_offsets[b + 1]; ++p) {
            const auto q = static_cast<std::size_t>(p);
            const std::int32_t begin = table.offsets[q], middle = table.split[q],
                               end = table.offsets[q + 1];
            bool clean = true;
            for (std::int32_t e = begin; e < end; ++e)
                clean = clean && table.entries[static_cast<std::size_t>(e)] >= lo &&
                        table.entries[static_cast<std::size_t>(e)] < hi;
            if (begin < middle && middle < end) // the last as j before the first as i
                clean = clean && table.entries[static_cast<std::size_t>(middle) - 1] <
                                     table.entries[static_cast<std::size_t>(middle)];
            if (!clean)
                halo.push_back(p);
        }
        halo_offsets[b + 1] = static_cast<std::int32_t>(halo.size());
    }
}

} // namespace hfdem
