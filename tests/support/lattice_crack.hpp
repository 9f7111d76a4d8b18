#pragma once

// The crack of the lazy-volume lattice (lazy_volume_lattice.hpp): bonds cut from the
// wetted left side towards the middle and wedged open step by step, so that they stop
// adjoining one after another (a topology change at each); and a stage's round trip
// through the checkpoint's bytes (the state codec).

#include "io/binary_codec.hpp"
#include "io/state_codec.hpp"
#include "lazy_volume_lattice.hpp"
#include "simulation/simulation_state.hpp"

#include <cstdint>
#include <memory>
#include <vector>

namespace hfdem::test {

inline constexpr int crack_row = rows / 2;       // the crack runs between this row and the next
inline constexpr int crack_columns = 20;         // from the left side to this column
inline constexpr int cut_step = 60;              // the bonds are broken here (the front is in)
inline constexpr double wedge_rate = 1e-8;       // m per step: the opening at the left side
inline constexpr double separation_limit = 5e-7; // g_s, m: passed by the mouth after ~60 steps

// The lattice column of particle q (rows alternate by half a spacing).
inline double column_of(std::size_t q) {
    const auto iy = static_cast<int>(q) / columns, ix = static_cast<int>(q) % columns;
    return ix + 0.5 * (iy % 2);
}

inline bool above_crack(std::size_t q) {
    return static_cast<int>(q) / columns > crack_row;
}

// The bonds across the crack: from a particle of crack_row left of crack_columns to the
// row above.
inline std::vector<std::int32_t> crack_bonds(const Bonds& bonds) {
    std::vector<std::int32_t> out;
    for (std::size_t k = 0; k < bonds.size(); ++k) {
        const auto i = static_cast<std::size_t>(bonds[k].i),
                   j = static_cast<std::size_t>(bonds[k].j);
        if (static_cast<int>(i) / columns == crack_row && above_crack(j) &&
            column_of(i) < crack_columns)
            out.push_back(static_cast<std::int32_t>(k));
    }
    return out;
}

// Step k's motion: that of the other lattice tests, and from cut_step on the wedge: the
// particles above the crack lifted by wedge_rate (1 - column / crack_columns) per step
// (an area-preserving shear above the crack but at its tip; the crack's own domains
// open).
inline void move_with_wedge(Particles& p, int k, std::uint64_t& seed) {
    move(p, k, seed);
    if (k < cut_step)
        return;
    for (std::size_t q = 0; q < p.size(); ++q)
        if (above_crack(q)) {
            const double share = 1.0 - column_of(q) / crack_columns;
            if (share > 0.0)
                p.position[q].y += wedge_rate * share;
        }
}

inline FluidParameters crack_parameters(VolumeUpdate mode, std::int64_t parallel_min_items = 1024) {
    FluidParameters p = parameters(0.3, mode);
    p.separation_limit = separation_limit;
    p.parallel_min_items = parallel_min_items;
    return p;
}

inline void cut(Stage& s, const std::vector<std::int32_t>& broken) {
    for (const std::int32_t k : broken)
        s.bonds[static_cast<std::size_t>(k)].intact = false;
    s.fluid.note_broken_bonds(broken);
}

// The checkpoint's bytes of a stage and the particles: written by the state codec, read
// back, and a stage restored from them.
inline std::unique_ptr<Stage> round_trip(const Stage& s, const Particles& particles,
                                         const FluidParameters& p, int threads) {
    SimulationState saved;
    saved.particles = particles;
    saved.bonds = s.bonds;
    saved.contacts = s.contacts;
    saved.fluid = s.fluid.state();
    std::string bytes;
    BinaryWriter writer(bytes);
    put_simulation_state(writer, saved);
    BinaryReader reader(bytes);
    const SimulationState read = get_simulation_state(reader);
    EXPECT_EQ(reader.remaining(), 0u);
    return std::make_unique<Stage>(read.particles, read.bonds, read.contacts, read.fluid, p,
                                   threads);
}

} // namespace hfdem::test
