#pragma once

#include "core/vec2.hpp"
#include "mechanics/pair_force.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace hfdem {

// The dashpots of one interaction as the pairwise-implicit ("shardlow") scheme applies
// them (docs/damping-and-time-step.md): the force evaluation of the step leaves them
// out of the forces and writes this record instead (geometry, and which dashpots act in
// the state it found: none when apart, no shear dashpot while sliding), and the sweep
// applies them after the springs' velocity update.
struct DashpotLink {
    Vec2 normal;          // n, from i to j (from the wall into the particle)
    double lever_i = 0.0; // shear-force levers about i's and j's centres (E6/E13)
    double lever_j = 0.0;
    double normal_damping = 0.0; // C_n acting now (0: none)
    double shear_damping = 0.0;  // C_s acting now (0: none)
    // Lower bound of the normal dashpot force: -(spring normal force) for a contact,
    // which takes no tension (section 4); -infinity for a bond.
    double normal_force_floor = -std::numeric_limits<double>::infinity();
};

// What a link's dashpots did: the forces (impulse / dt) on the pair, for the outputs.
inline PairForce dashpot_pair_force(Vec2 normal, double normal_force, double shear_force,
                                    double lever_i, double lever_j) {
    // The conventions of E13 in bond_law.cpp: force on j = F_n n - F_s s,
    // moments l_i F_s and l_j F_s.
    return {normal_force * normal - shear_force * perp(normal), lever_i * shear_force,
            lever_j * shear_force};
}

// Velocity gains of one particle: dt / m and dt / J.
struct ParticleGains {
    double translation;
    double rotation;
};

// How much of one pair's relative velocity a pass removes. Backward Euler over dt on the
// pair alone, u' = -C a u: u+ = u / (1 + C a), the dashpot force F = -C u+ =
// -[C / (1 + C a)] u (a the pair's inverse effective mass times dt). Each of the
// symmetric sweep's two passes takes the square root of that factor, u+ = u / s with
// s = sqrt(1 + C a), F = -[C / (s (1 + s))] u, so that the two passes over a pair alone
// are the same backward Euler step (docs/damping-and-time-step.md). The first half pass
// leaves its responses in the link (in place of the dashpot coefficients, which the
// force evaluation writes again next step) and the second reuses them: the square roots
// and divisions are paid once per step.
enum class DashpotPass { whole_step, first_half, second_half };

template <DashpotPass Pass> inline double dashpot_response(double& damping, double a) {
    if constexpr (Pass == DashpotPass::whole_step) {
        return damping / (1.0 + damping * a);
    } else if constexpr (Pass == DashpotPass::first_half) {
        const double s = std::sqrt(1.0 + damping * a);
        damping = damping / (s * (1.0 + s)); // the response, for the second half
        return damping;
    } else {
        return damping; // the first half's response
    }
}

// Applies one pair's dashpots by backward Euler on the pair alone (equal and opposite
// impulses at the contact point, so linear and angular momentum are exact). The
// relative normal velocity u_n = (v_j - v_i) . n and the shear one
// u_s = (v_j - v_i) . s - (l_i w_i + l_j w_j) each obey u' = -C a u within the pair, with
// a the pair's inverse effective mass; each pass scales them by a factor in (0, 1]
// (dashpot_response), which only reduces |u|: the sweep is stable at any dt. The normal
// dashpot force is bounded below by the link's floor; a half pass lowers it by the force
// it applied, so that the two passes together keep the bound. Updates the velocities and
// returns the dashpot forces applied (impulse / dt).
template <DashpotPass Pass>
inline PairForce apply_pair_dashpots(DashpotLink& link, ParticleGains gi, ParticleGains gj,
                                     Vec2& vi, Vec2& vj, double& wi, double& wj) {
    const Vec2 n = link.normal, s = perp(n);
    double fn = 0.0, fs = 0.0;
    if (link.normal_damping > 0.0) {
        // The response first: it does not wait for the velocities, so its division
        // overlaps their loads (u / (1 + ...) put it on the critical path).
        const double response =
            dashpot_response<Pass>(link.normal_damping, gi.translation + gj.translation);
        fn = -response * dot(vj - vi, n);
        fn = fn > link.normal_force_floor ? fn : link.normal_force_floor;
        if constexpr (Pass != DashpotPass::whole_step)
            link.normal_force_floor -= fn;
        vj += (fn * gj.translation) * n;
        vi -= (fn * gi.translation) * n;
    }
    if (link.shear_damping > 0.0) {
        const double li = link.lever_i, lj = link.lever_j;
        const double a =
            gi.translation + gj.translation + li * li * gi.rotation + lj * lj * gj.rotation;
        const double response = dashpot_response<Pass>(link.shear_damping, a);
        fs = response * (dot(vj - vi, s) - (li * wi + lj * wj));
        vj -= (fs * gj.translation) * s;
        vi += (fs * gi.translation) * s;
        wi += li * fs * gi.rotation;
        wj += lj * fs * gj.rotation;
    }
    return dashpot_pair_force(n, fn, fs, link.lever_i, link.lever_j);
}

// The whole-step pass on a link that stays as it is.
inline PairForce apply_pair_dashpots(const DashpotLink& link, ParticleGains gi, ParticleGains gj,
                                     Vec2& vi, Vec2& vj, double& wi, double& wj) {
    DashpotLink copy = link;
    return apply_pair_dashpots<DashpotPass::whole_step>(copy, gi, gj, vi, vj, wi, wj);
}

// The same against a rigid wall moving at `wall_velocity` (the wall plays i, infinitely
// heavy; the particle plays j, lever_j).
template <DashpotPass Pass>
inline PairForce apply_wall_dashpots(DashpotLink& link, ParticleGains g, Vec2 wall_velocity,
                                     Vec2& v, double& w) {
    const Vec2 n = link.normal, s = perp(n);
    double fn = 0.0, fs = 0.0;
    if (link.normal_damping > 0.0) {
        fn =
            -dashpot_response<Pass>(link.normal_damping, g.translation) * dot(v - wall_velocity, n);
        fn = fn > link.normal_force_floor ? fn : link.normal_force_floor;
        if constexpr (Pass != DashpotPass::whole_step)
            link.normal_force_floor -= fn;
        v += (fn * g.translation) * n;
    }
    if (link.shear_damping > 0.0) {
        const double l = link.lever_j;
        fs = dashpot_response<Pass>(link.shear_damping, g.translation + l * l * g.rotation) *
             (dot(v - wall_velocity, s) - l * w);
        v -= (fs * g.translation) * s;
        w += l * fs * g.rotation;
    }
    return dashpot_pair_force(n, fn, fs, 0.0, link.lever_j);
}

inline PairForce apply_wall_dashpots(const DashpotLink& link, ParticleGains g, Vec2 wall_velocity,
                                     Vec2& v, double& w) {
    DashpotLink copy = link;
    return apply_wall_dashpots<DashpotPass::whole_step>(copy, g, wall_velocity, v, w);
}

// An order of the pairs (i, j) in which the sweep can run in parallel and still give the
// same result on any number of threads. The pair list is cut into blocks of block_size
// consecutive pairs, each swept in list order by one thread (so the sweep streams the
// records as the force loop does: a colouring of single pairs scattered each colour over
// the whole list and made the sweep cost more than the bond loop); the blocks are
// coloured greedily in list order so that no two blocks of one colour share a particle
// (their updates commute). Blocks that find no colour among the first max_colours go to
// a last, serial group in list order. Within a block the pairs are ordered by a greedy
// edge colouring of the block alone (pairs of one local colour share no particle): in
// list order each pair would wait for its predecessor's update of their common particle
// (bonds listed by i share i), a chain of divisions; so ordered, consecutive updates are
// independent and overlap. Nothing depends on the thread count.
struct SweepOrder {
    static constexpr std::int32_t max_colours = 64;
    static constexpr std::int32_t default_block_size = 256;
    std::int32_t block_size = default_block_size;
    std::int32_t pair_count = 0;
    // A pair of the sweep with its particles, so that the sweep reads neither the pair
    // records (a bond's is 96 bytes for the two indices) nor an index table.
    struct Entry {
        std::int32_t pair, i, j;
    };
    std::vector<Entry> order;                 // the pairs, block by block (see above)
    std::vector<std::int32_t> blocks;         // block indices, colour by colour
    std::vector<std::int32_t> colour_offsets; // colour c is blocks[offsets[c], offsets[c+1])
    std::vector<std::int32_t> serial;         // blocks left for the serial group
    std::vector<std::uint64_t> used;          // scratch: the colours at each particle
    std::vector<std::uint64_t> used_in_block; // scratch: the same within one block

    std::size_t colour_count() const {
        return colour_offsets.empty() ? 0 : colour_offsets.size() - 1;
    }
    std::int32_t block_begin(std::int32_t block) const { return block * block_size; }
    std::int32_t block_end(std::int32_t block) const {
        return block_size * (block + 1) < pair_count ? block_size * (block + 1) : pair_count;
    }
    template <class PairRange>
    void build(std::size_t particle_count, const PairRange& pairs,
               std::int32_t pairs_per_block = default_block_size);

  private:
    template <class PairRange>
    void order_within_blocks(std::size_t particle_count, const PairRange& pairs);
};

template <class PairRange>
void SweepOrder::order_within_blocks(std::size_t particle_count, const PairRange& pairs) {
    order.resize(static_cast<std::size_t>(pair_count));
    used_in_block.assign(particle_count, 0);
    std::vector<std::int32_t> local_colour(static_cast<std::size_t>(block_size));
    std::vector<std::int32_t> local_counts(max_colours + 2);
    const std::int32_t block_count = (pair_count + block_size - 1) / block_size;
    for (std::int32_t b = 0; b < block_count; ++b) {
        const std::int32_t begin = block_begin(b), end = block_end(b);
        std::fill(local_counts.begin(), local_counts.end(), 0);
        for (std::int32_t k = begin; k < end; ++k) {
            const auto& p = pairs[static_cast<std::size_t>(k)];
            std::uint64_t& at_i = used_in_block[static_cast<std::size_t>(p.i)];
            std::uint64_t& at_j = used_in_block[static_cast<std::size_t>(p.j)];
            const std::uint64_t taken = at_i | at_j;
            // No free colour: after all the others (any order within a block is valid).
            const std::int32_t c = taken == ~std::uint64_t{0}
                                       ? max_colours
                                       : static_cast<std::int32_t>(__builtin_ctzll(~taken));
            if (c < max_colours) {
                at_i |= std::uint64_t{1} << c;
                at_j |= std::uint64_t{1} << c;
            }
            local_colour[static_cast<std::size_t>(k - begin)] = c;
            ++local_counts[static_cast<std::size_t>(c) + 1];
        }
        for (std::size_t c = 1; c < local_counts.size(); ++c)
            local_counts[c] += local_counts[c - 1]; // now each colour's first slot
        for (std::int32_t k = begin; k < end; ++k) {
            const auto& p = pairs[static_cast<std::size_t>(k)];
            order[static_cast<std::size_t>(
                begin + local_counts[static_cast<std::size_t>(
                            local_colour[static_cast<std::size_t>(k - begin)])]++)] = {
                k, static_cast<std::int32_t>(p.i), static_cast<std::int32_t>(p.j)};
        }
        for (std::int32_t k = begin; k < end; ++k) { // clear the block's particles
            const auto& p = pairs[static_cast<std::size_t>(k)];
            used_in_block[static_cast<std::size_t>(p.i)] = 0;
            used_in_block[static_cast<std::size_t>(p.j)] = 0;
        }
    }
}

template <class PairRange>
void SweepOrder::build(std::size_t particle_count, const PairRange& pairs,
                       std::int32_t pairs_per_block) {
    block_size = pairs_per_block;
    pair_count = static_cast<std::int32_t>(pairs.size());
    used.assign(particle_count, 0);
    serial.clear();
    const std::int32_t block_count = (pair_count + block_size - 1) / block_size;
    std::vector<std::int32_t> colour_of(static_cast<std::size_t>(block_count), -1);
    std::vector<std::int32_t> counts(max_colours + 1, 0);
    std::int32_t colours = 0;
    for (std::int32_t b = 0; b < block_count; ++b) {
        std::uint64_t taken = 0;
        for (std::int32_t k = block_begin(b); k < block_end(b); ++k) {
            const auto& p = pairs[static_cast<std::size_t>(k)];
            taken |= used[static_cast<std::size_t>(p.i)] | used[static_cast<std::size_t>(p.j)];
        }
        if (taken == ~std::uint64_t{0}) {
            serial.push_back(b);
            continue;
        }
        const auto c = static_cast<std::int32_t>(__builtin_ctzll(~taken));
        const std::uint64_t bit = std::uint64_t{1} << c;
        for (std::int32_t k = block_begin(b); k < block_end(b); ++k) {
            const auto& p = pairs[static_cast<std::size_t>(k)];
            used[static_cast<std::size_t>(p.i)] |= bit;
            used[static_cast<std::size_t>(p.j)] |= bit;
        }
        colour_of[static_cast<std::size_t>(b)] = c;
        ++counts[static_cast<std::size_t>(c) + 1];
        colours = c + 1 > colours ? c + 1 : colours;
    }
    order_within_blocks(particle_count, pairs);
    colour_offsets.assign(static_cast<std::size_t>(colours) + 1, 0);
    for (std::int32_t c = 0; c < colours; ++c)
        colour_offsets[static_cast<std::size_t>(c) + 1] =
            colour_offsets[static_cast<std::size_t>(c)] + counts[static_cast<std::size_t>(c) + 1];
    blocks.resize(static_cast<std::size_t>(colour_offsets.back()));
    std::vector<std::int32_t> cursor(colour_offsets.begin(), colour_offsets.end());
    for (std::int32_t b = 0; b < block_count; ++b)
        if (const std::int32_t c = colour_of[static_cast<std::size_t>(b)]; c >= 0)
            blocks[static_cast<std::size_t>(cursor[static_cast<std::size_t>(c)]++)] = b;
}

} // namespace hfdem
