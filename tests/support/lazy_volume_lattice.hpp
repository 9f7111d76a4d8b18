#pragma once

// The bench of the lazy apparent-volume tests (fluid/apparent_volumes.hpp): a bonded
// triangular lattice of 4,600 domains (three update blocks) whose left side is held at a
// pressure, so that a wet front advances; a fluid stage on its own copy of the records;
// the imposed motion (a strain, a jitter, one particle pushed into the triangles ahead of
// it); and the bit-for-bit comparisons of two inventories.

#include "core/vec2.hpp"
#include "fluid/apparent_volumes.hpp"
#include "fluid/fluid_coupling.hpp"
#include "model/bonds.hpp"
#include "model/contacts.hpp"
#include "model/particles.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <gtest/gtest.h>
#include <omp.h>
#include <string>

namespace hfdem::test {

inline constexpr double radius = 0.5e-3;
inline constexpr double spacing = 2.0 * radius;
inline constexpr double thickness = 1.0;
inline constexpr double density = 2620.0;
inline constexpr int columns = 52, rows = 46;
inline constexpr double margin = 1e-3; // between the lattice and the outline
inline constexpr double dt = 2e-4;     // fluid time step, s

inline std::uint64_t bits(double v) {
    return std::bit_cast<std::uint64_t>(v);
}

struct Lattice {
    Particles particles;
    Bonds bonds;
    Contacts contacts;
    double width = 0.0, height = 0.0;
};

// Rows of `columns` particles, every other row shifted by half a spacing, bonded to
// their six neighbours at the bonding distance (no force: every aperture is w0).
inline Lattice triangular_lattice() {
    Lattice l;
    const double row_height = std::sqrt(3.0) * radius;
    for (int iy = 0; iy < rows; ++iy)
        for (int ix = 0; ix < columns; ++ix) {
            const double x = margin + radius + spacing * (ix + 0.5 * (iy % 2));
            l.particles.add({x, margin + radius + row_height * iy}, radius, density, thickness);
        }
    l.width = 2.0 * margin + spacing * (columns + 0.5);
    l.height = 2.0 * margin + 2.0 * radius + row_height * (rows - 1);
    const auto id = [](int ix, int iy) { return static_cast<std::int32_t>(iy * columns + ix); };
    const auto bond = [&](std::int32_t i, std::int32_t j) {
        Bond b;
        b.i = i;
        b.j = j;
        b.rest_distance = norm(l.particles.position[static_cast<std::size_t>(j)] -
                               l.particles.position[static_cast<std::size_t>(i)]);
        l.bonds.push_back(b);
    };
    for (int iy = 0; iy < rows; ++iy)
        for (int ix = 0; ix < columns; ++ix) {
            if (ix + 1 < columns)
                bond(id(ix, iy), id(ix + 1, iy));
            if (iy + 1 < rows) {
                // The row above is shifted right on odd rows, left on even ones.
                const int left = iy % 2 == 0 ? ix - 1 : ix;
                for (const int jx : {left, left + 1})
                    if (jx >= 0 && jx < columns)
                        bond(id(ix, iy), id(jx, iy + 1));
            }
        }
    return l;
}

// The left side at `inlet` (a wet front advances from it when > 0), the right one drained,
// top and bottom sealed.
inline FluidParameters parameters(double initial_saturation, VolumeUpdate mode,
                                  double inlet = 0.3e6) {
    FluidParameters p;
    p.inventory.initial_saturation = initial_saturation;
    p.inventory.floor_fraction = 0.1;
    p.boundaries[static_cast<std::size_t>(WallSide::left)] = {FluidBoundaryKind::fixed_pressure,
                                                              inlet};
    p.boundaries[static_cast<std::size_t>(WallSide::right)] = {FluidBoundaryKind::fixed_pressure,
                                                               0.0};
    p.volume_update = mode;
    return p;
}

// One fluid stage on its own copy of the records (the adjacency pass writes their
// flags), stepped at the positions of the shared particles.
struct Stage {
    Bonds bonds;
    Contacts contacts;
    FluidCoupling fluid;
    int threads = 1;
    Stage(const Lattice& l, const FluidParameters& p, int thread_count)
        : bonds(l.bonds), contacts(l.contacts), threads(thread_count) {
        fluid.start(p, l.particles, bonds, contacts, {}, l.width, l.height, thickness);
    }
    // A stage resumed from a checkpoint: the records and the fluid state as decoded.
    Stage(const Particles& particles, const Bonds& saved_bonds, const Contacts& saved_contacts,
          const FluidState& state, const FluidParameters& p, int thread_count)
        : bonds(saved_bonds), contacts(saved_contacts), threads(thread_count) {
        fluid.restore(p, state, particles, bonds, contacts, thickness);
    }
    void step(const Particles& particles) {
        const int saved = omp_get_max_threads();
        omp_set_num_threads(threads);
        fluid.step(particles, bonds, contacts, dt);
        omp_set_num_threads(saved);
    }
};

// The fields the lazy inventory keeps exact for every domain between updates.
inline void expect_same_exact_fields(const DomainInventory& lazy, const DomainInventory& every,
                                     const std::string& where) {
    ASSERT_EQ(lazy.size(), every.size());
    for (std::size_t d = 0; d < every.size(); ++d) {
        ASSERT_EQ(bits(lazy.pressure[d]), bits(every.pressure[d])) << where << " domain " << d;
        ASSERT_EQ(bits(lazy.fluid_volume[d]), bits(every.fluid_volume[d])) << where << " " << d;
        ASSERT_EQ(bits(lazy.solid_volume[d]), bits(every.solid_volume[d])) << where << " " << d;
        ASSERT_EQ(bits(lazy.floor_volume[d]), bits(every.floor_volume[d])) << where << " " << d;
        ASSERT_EQ(lazy.hit_floor[d], every.hit_floor[d]) << where << " domain " << d;
        ASSERT_EQ(lazy.saturated_dry[d], every.saturated_dry[d]) << where << " domain " << d;
        ASSERT_EQ(lazy.saturated(d), every.saturated(d)) << where << " domain " << d;
    }
    ASSERT_EQ(lazy.counters.floor_hits, every.counters.floor_hits) << where;
    ASSERT_EQ(lazy.counters.floor_domains, every.counters.floor_domains) << where;
    ASSERT_EQ(lazy.counters.saturated_without_inflow, every.counters.saturated_without_inflow)
        << where;
    ASSERT_EQ(bits(lazy.counters.floor_capacity), bits(every.counters.floor_capacity)) << where;
}

// ... and, brought up to date, all of it.
inline void expect_same_inventory(const FluidCoupling& lazy, const FluidCoupling& every,
                                  const std::string& where) {
    const DomainInventory& a = lazy.inventory(); // synchronised
    const DomainInventory& b = every.inventory();
    expect_same_exact_fields(a, b, where);
    for (std::size_t d = 0; d < b.size(); ++d) {
        ASSERT_EQ(bits(a.apparent_volume[d]), bits(b.apparent_volume[d])) << where << " " << d;
        ASSERT_EQ(bits(lazy.network().domains()[d].area), bits(every.network().domains()[d].area))
            << where << " domain " << d;
    }
    ASSERT_EQ(bits(a.counters.capacity_change), bits(b.counters.capacity_change)) << where;
    const FluidBalanceReport ra = lazy.balance_report(), rb = every.balance_report();
    ASSERT_EQ(bits(ra.injected), bits(rb.injected)) << where;
    ASSERT_EQ(bits(ra.total_outflow), bits(rb.total_outflow)) << where;
    ASSERT_EQ(bits(ra.stored), bits(rb.stored)) << where;
}

// The particle that pushes into the triangles ahead of it: in the middle of the lattice,
// along +x.
inline std::size_t squeezer() {
    return static_cast<std::size_t>((rows / 2) * columns + columns / 2);
}

// Step k's motion: a uniform strain about the centre (compression along x, extension
// along y, 8e-5 and 4e-5 over the run), a jitter of 1e-10 m per step, and the squeezer
// pushed by 1e-8 m per step (3 um over 300 steps, 0.35 % of the area of the triangles
// ahead of it: they pass saturation (0.14 % at S_0 = 0.3) and the floor (0.18 %)).
inline void move(Particles& p, int k, std::uint64_t& seed) {
    const Vec2 centre{0.5 * columns * spacing, 0.5 * rows * spacing};
    for (std::size_t q = 0; q < p.size(); ++q) {
        const Vec2 r = p.position[q] - centre;
        seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
        const double jx = static_cast<double>(seed >> 40) / static_cast<double>(1ULL << 24) - 0.5;
        seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
        const double jy = static_cast<double>(seed >> 40) / static_cast<double>(1ULL << 24) - 0.5;
        p.position[q] += Vec2{-2e-7 * r.x + 2e-10 * jx, 1e-7 * r.y + 2e-10 * jy};
    }
    if (k < 300)
        p.position[squeezer()].x += 1e-8;
}

} // namespace hfdem::test
