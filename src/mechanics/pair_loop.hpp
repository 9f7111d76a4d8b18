#pragma once

// The loop over the interaction records of one pair law, written once for bonds and
// contacts (HOOMD-blue's PotentialPair<evaluator> is the model: the law is a small type,
// the loop is this template). A new particle-particle law is a new law type; the engine
// calls this loop with it.

#include "core/vec2.hpp"
#include "mechanics/dashpot_sweep.hpp"
#include "mechanics/pair_force.hpp"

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
// For every record k the loop forms the relative kinematics of its particles (spec
// section 1), writes the law's forces to forces[k] and, when `dashpots` is not null (the
// pairwise-implicit scheme), lets the law write its deferred dashpots to dashpots[k]
// (cleared for a separated pair). Records whose evaluation reports an event are appended
// to (*events_by_thread)[thread] (one list per OpenMP thread, sized by the caller; null
// for a law that reports none), each thread's in record order over its static chunk, so
// the engine can merge them in a fixed order. Records are independent, so the results
// do not depend on the threads.
template <class Law>
void evaluate_pairs(const Law& law, const PairLoopParticles& particles,
                    std::span<typename Law::Record> records, PairForce* __restrict forces,
                    DashpotLink* __restrict dashpots,
                    std::vector<std::vector<std::int32_t>>* events_by_thread,
                    std::int64_t parallel_min_items) {
    const auto count = static_cast<std::int64_t>(records.size());
    typename Law::Record* __restrict record_data = records.data();
    const Vec2* __restrict position = particles.position;
    const Vec2* __restrict velocity = particles.velocity;
    const double* __restrict spin = particles.spin;
    const double* __restrict radius = particles.radius;
#pragma omp parallel if (count >= parallel_min_items)
    {
        std::vector<std::int32_t>* events =
            events_by_thread != nullptr
                ? &(*events_by_thread)[static_cast<std::size_t>(omp_get_thread_num())]
                : nullptr;
#pragma omp for schedule(static)
        for (std::int64_t k = 0; k < count; ++k) {
            auto& record = record_data[k];
            const auto i = static_cast<std::size_t>(record.i);
            const auto j = static_cast<std::size_t>(record.j);
            DashpotLink* link = dashpots != nullptr ? dashpots + k : nullptr;
            if constexpr (Law::skips_separated) {
                const Vec2 delta = position[j] - position[i];
                const double reach = radius[i] + radius[j];
                if (norm_squared(delta) >= reach * reach) {
                    law.separate(record);
                    forces[k] = PairForce{};
                    if (link != nullptr)
                        *link = DashpotLink{};
                    continue;
                }
            }
            const PairKinematics kin = pair_kinematics(position[i], position[j], velocity[i],
                                                       velocity[j], spin[i], spin[j]);
            const PairOutcome outcome = law.evaluate(record, kin, radius[i], radius[j], link);
            forces[k] = outcome.force;
            if (outcome.event && events != nullptr)
                events->push_back(static_cast<std::int32_t>(k));
        }
    }
}

} // namespace hfdem
