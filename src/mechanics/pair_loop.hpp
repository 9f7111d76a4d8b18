#pragma once

// The loop over the interaction records of one pair law, written once for bonds and
// contacts (HOOMD-blue's PotentialPair<evaluator> is the model: the law is a small type,
// the loop is this template). A new particle-particle law is a new law type; the engine
// calls this loop with it.

#include "core/vec2.hpp"
#include "mechanics/dashpot_sweep.hpp"
#include "mechanics/pair_force.hpp"
#include "mechanics/scatter_blocks.hpp"

#include <cstdint>
#include <omp.h>
#include <span>
#include <vector>

namespace hfdem {

// What the pair loop reads of the particles. Restrict pointers: the records, forces and
// dashpot links written in the loop alias none of it, so its addresses stay in registers.
struct PairLoopParticles {
    const Vec2* __restrict position;
    const Vec2* __restrict velocity;
    const double* __restrict spin;
    const double* __restrict radius;
};

// What a law's evaluation gives the loop: the forces on the pair, and whether the record
// changed in a way the engine must hear of (a bond that broke at this evaluation).
struct PairOutcome {
    PairForce force;
    bool event = false;
};

// The law type supplies
//   using Record = ...;            with int32 fields i, j (the particles)
//   static constexpr bool skips_separated;   true: pairs farther apart than r_i + r_j
//       get law.separate(record) and no force, before any kinematics are formed (an
//       unbonded contact's shortcut: most candidate pairs are apart)
//   void separate(Record&) const;  (only when skips_separated)
//   PairOutcome evaluate(Record&, const PairKinematics&, double r_i, double r_j,
//                        DashpotLink* deferred) const;

// One record's evaluation, the body of both loops below: the law's forces on the pair
// (none for a separated pair of a law that skips those, whose dashpots it clears).
template <class Law>
inline PairOutcome evaluate_record(const Law& law, typename Law::Record& record,
                                   const Vec2* __restrict position, const Vec2* __restrict velocity,
                                   const double* __restrict spin, const double* __restrict radius,
                                   DashpotLink* link) {
    const auto i = static_cast<std::size_t>(record.i);
    const auto j = static_cast<std::size_t>(record.j);
    if constexpr (Law::skips_separated) {
        const Vec2 delta = position[j] - position[i];
        const double reach = radius[i] + radius[j];
        if (norm_squared(delta) >= reach * reach) {
            law.separate(record);
            if (link != nullptr)
                *link = DashpotLink{};
            return PairOutcome{};
        }
    }
    const PairKinematics kin =
        pair_kinematics(position[i], position[j], velocity[i], velocity[j], spin[i], spin[j]);
    return law.evaluate(record, kin, radius[i], radius[j], link);
}

// Where the fused loop adds its forces: each particle's force and moment, and whether
// the loop first sets its particles' sums to zero (the bonds, the first terms) or adds
// onto what they hold (the contacts, after the bonds).
struct PairLoopSums {
    Vec2* __restrict force;
    double* __restrict moment;
    bool from_zero = true;
};

// The pair loop, with the per-particle sums fused in (mechanics/scatter_blocks.hpp). For
// every record k it forms the relative kinematics of its particles (spec section 1),
// writes the law's forces to forces[k] (outputs, the dashpot sweep and the fluid read
// them) and, when `dashpots` is not null (the pairwise-implicit scheme), lets the law
// write its deferred dashpots to dashpots[k] (cleared for a separated pair). Over the
// blocks, one thread per block, each block's records in order, it sets its
// particles' sums to zero (sums.from_zero) and then adds every record's forces to those
// of its two particles that are the block's own (i always is: ScatterBlocks cuts the
// records by i): -force_on_j and moment_i to i, force_on_j and moment_j to j, the
// gather's terms.
// Every particle not in the blocks' halo then holds the gather's sum of its records bit
// for bit; the caller sums the halo particles again (through the Incidence table).
// Records whose evaluation reports an event are appended to (*events_by_thread)[thread]
// (one list per OpenMP thread, sized by the caller; null for a law that reports none);
// a thread's blocks are consecutive, so its events are in record order, and the engine
// merges the lists in a fixed order. Nothing depends on the number of threads.
template <class Law>
void evaluate_pairs_scattered(const Law& law, const PairLoopParticles& particles,
                              std::span<typename Law::Record> records, PairForce* __restrict forces,
                              DashpotLink* __restrict dashpots,
                              std::vector<std::vector<std::int32_t>>* events_by_thread,
                              const ScatterBlocks& blocks, const PairLoopSums& sums,
                              std::int64_t parallel_min_items) {
    const auto count = static_cast<std::int64_t>(records.size());
    const auto block_count = static_cast<std::int64_t>(blocks.block_count());
    typename Law::Record* __restrict record_data = records.data();
    const Vec2* __restrict position = particles.position;
    const Vec2* __restrict velocity = particles.velocity;
    const double* __restrict spin = particles.spin;
    const double* __restrict radius = particles.radius;
    Vec2* __restrict force_out = sums.force;
    double* __restrict moment_out = sums.moment;
    const std::int32_t* __restrict particle_offsets = blocks.particle_offsets.data();
    const std::int32_t* __restrict record_offsets = blocks.record_offsets.data();
#pragma omp parallel if (count >= parallel_min_items && block_count > 1)
    {
        std::vector<std::int32_t>* events =
            events_by_thread != nullptr
                ? &(*events_by_thread)[static_cast<std::size_t>(omp_get_thread_num())]
                : nullptr;
#pragma omp for schedule(static)
        for (std::int64_t b = 0; b < block_count; ++b) {
            const std::int32_t first = particle_offsets[b], last = particle_offsets[b + 1];
            if (sums.from_zero)
                for (std::int32_t p = first; p < last; ++p) {
                    force_out[p] = Vec2{};
                    moment_out[p] = 0.0;
                }
            for (std::int64_t k = record_offsets[b]; k < record_offsets[b + 1]; ++k) {
                DashpotLink* link = dashpots != nullptr ? dashpots + k : nullptr;
                const PairOutcome outcome =
                    evaluate_record(law, record_data[k], position, velocity, spin, radius, link);
                const PairForce& f = outcome.force;
                forces[k] = f;
                const std::int32_t i = record_data[k].i, j = record_data[k].j;
                force_out[i] -= f.force_on_j;
                moment_out[i] += f.moment_i;
                if (j >= first && j < last) {
                    force_out[j] += f.force_on_j;
                    moment_out[j] += f.moment_j;
                }
                if (outcome.event && events != nullptr)
                    events->push_back(static_cast<std::int32_t>(k));
            }
        }
    }
}

} // namespace hfdem
