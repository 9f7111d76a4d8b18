#pragma once

#include "core/vec2.hpp"
#include "mechanics/pair_force.hpp"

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

// Applies one pair's dashpots by backward Euler on the pair alone (equal and opposite
// impulses at the contact point, so linear and angular momentum are exact). The
// relative normal velocity u_n = (v_j - v_i) . n and the shear one
// u_s = (v_j - v_i) . s - (l_i w_i + l_j w_j) each obey u' = -C a u within the pair, with
// a the pair's inverse effective mass; backward Euler gives u+ = u / (1 + dt C a) and the
// dashpot force F = -C u+, which only reduces |u|: the sweep is stable at any dt.
// Updates the velocities and returns the dashpot forces applied.
inline PairForce apply_pair_dashpots(const DashpotLink& link, ParticleGains gi, ParticleGains gj,
                                     Vec2& vi, Vec2& vj, double& wi, double& wj) {
    const Vec2 n = link.normal, s = perp(n);
    double fn = 0.0, fs = 0.0;
    if (link.normal_damping > 0.0) {
        const double un = dot(vj - vi, n);
        const double a = gi.translation + gj.translation;
        fn = -link.normal_damping * un / (1.0 + link.normal_damping * a);
        fn = fn > link.normal_force_floor ? fn : link.normal_force_floor;
        vj += (fn * gj.translation) * n;
        vi -= (fn * gi.translation) * n;
    }
    if (link.shear_damping > 0.0) {
        const double li = link.lever_i, lj = link.lever_j;
        const double us = dot(vj - vi, s) - (li * wi + lj * wj);
        const double a =
            gi.translation + gj.translation + li * li * gi.rotation + lj * lj * gj.rotation;
        fs = link.shear_damping * us / (1.0 + link.shear_damping * a);
        vj -= (fs * gj.translation) * s;
        vi += (fs * gi.translation) * s;
        wi += li * fs * gi.rotation;
        wj += lj * fs * gj.rotation;
    }
    return dashpot_pair_force(n, fn, fs, link.lever_i, link.lever_j);
}

// The same against a rigid wall moving at `wall_velocity` (the wall plays i, infinitely
// heavy; the particle plays j, lever_j).
inline PairForce apply_wall_dashpots(const DashpotLink& link, ParticleGains g, Vec2 wall_velocity,
                                     Vec2& v, double& w) {
    const Vec2 n = link.normal, s = perp(n);
    double fn = 0.0, fs = 0.0;
    if (link.normal_damping > 0.0) {
        const double un = dot(v - wall_velocity, n);
        fn = -link.normal_damping * un / (1.0 + link.normal_damping * g.translation);
        fn = fn > link.normal_force_floor ? fn : link.normal_force_floor;
        v += (fn * g.translation) * n;
    }
    if (link.shear_damping > 0.0) {
        const double l = link.lever_j;
        const double us = dot(v - wall_velocity, s) - l * w;
        fs = link.shear_damping * us /
             (1.0 + link.shear_damping * (g.translation + l * l * g.rotation));
        v -= (fs * g.translation) * s;
        w += l * fs * g.rotation;
    }
    return dashpot_pair_force(n, fn, fs, 0.0, link.lever_j);
}

// An order of the pairs (i, j) in which the sweep can run in parallel and still give the
// same result on any number of threads: greedy edge colouring in pair order, so that no
// two pairs of one colour share a particle (their updates commute). Pairs that find no
// colour among the first max_colours go to a last, serial group in pair order.
struct SweepOrder {
    static constexpr std::int32_t max_colours = 64;
    std::vector<std::int32_t> order;          // pair indices, colour by colour
    std::vector<std::int32_t> colour_offsets; // colour c is order[offsets[c], offsets[c+1])
    std::vector<std::int32_t> serial;         // pairs left for the serial group
    std::vector<std::uint64_t> used;          // scratch: the colours at each particle

    std::size_t colour_count() const {
        return colour_offsets.empty() ? 0 : colour_offsets.size() - 1;
    }
    template <class PairRange> void build(std::size_t particle_count, const PairRange& pairs);
};

template <class PairRange>
void SweepOrder::build(std::size_t particle_count, const PairRange& pairs) {
    used.assign(particle_count, 0);
    serial.clear();
    std::vector<std::int32_t> colour_of;
    colour_of.reserve(pairs.size());
    std::int32_t colours = 0;
    std::vector<std::int32_t> counts(max_colours + 1, 0);
    for (const auto& p : pairs) {
        const std::uint64_t taken =
            used[static_cast<std::size_t>(p.i)] | used[static_cast<std::size_t>(p.j)];
        if (taken == ~std::uint64_t{0}) {
            colour_of.push_back(-1);
            serial.push_back(static_cast<std::int32_t>(colour_of.size() - 1));
            continue;
        }
        const auto c = static_cast<std::int32_t>(__builtin_ctzll(~taken));
        used[static_cast<std::size_t>(p.i)] |= std::uint64_t{1} << c;
        used[static_cast<std::size_t>(p.j)] |= std::uint64_t{1} << c;
        colour_of.push_back(c);
        ++counts[static_cast<std::size_t>(c) + 1];
        colours = c + 1 > colours ? c + 1 : colours;
    }
    colour_offsets.assign(static_cast<std::size_t>(colours) + 1, 0);
    for (std::int32_t c = 0; c < colours; ++c)
        colour_offsets[static_cast<std::size_t>(c) + 1] =
            colour_offsets[static_cast<std::size_t>(c)] + counts[static_cast<std::size_t>(c) + 1];
    order.resize(static_cast<std::size_t>(colour_offsets.back()));
    std::vector<std::int32_t> cursor(colour_offsets.begin(), colour_offsets.end());
    for (std::size_t k = 0; k < colour_of.size(); ++k)
        if (colour_of[k] >= 0)
            order[static_cast<std::size_t>(cursor[static_cast<std::size_t>(colour_of[k])]++)] =
                static_cast<std::int32_t>(k);
}

} // namespace hfdem
