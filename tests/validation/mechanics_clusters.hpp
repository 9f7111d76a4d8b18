#pragma once

// Small hand-made specimens for the mechanics validation tests (not the production
// packing of spec section 7, so that these tests depend on the mechanics alone).

#include "../support/single_thread.hpp"
#include "core/random.hpp"
#include "core/vec2.hpp"
#include "model/bonds.hpp"
#include "model/particles.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <omp.h>
#include <stdexcept>
#include <vector>

namespace hfdem::test {

struct Disk {
    Vec2 centre;
    double radius = 0.0;
};

// Places disks of the given radii one by one, each tangent to two disks already placed
// (so it touches at least two: every disk is bonded to the cluster), at the feasible
// tangent spot nearest the origin. A spot is feasible when the new disk keeps a gap of
// at least `min_gap` to every other disk, so the only touching pairs are the tangent
// ones (exact to round-off) and no unbonded pair is about to touch.
inline std::vector<Disk> tangent_cluster(const std::vector<double>& radii, double min_gap) {
    std::vector<Disk> disks;
    if (radii.empty())
        return disks;
    disks.push_back({{0.0, 0.0}, radii[0]});
    if (radii.size() > 1)
        disks.push_back({{radii[0] + radii[1], 0.0}, radii[1]});
    for (std::size_t k = 2; k < radii.size(); ++k) {
        const double r = radii[k];
        double best_distance = std::numeric_limits<double>::infinity();
        Vec2 best{};
        for (std::size_t a = 0; a < disks.size(); ++a) {
            for (std::size_t b = a + 1; b < disks.size(); ++b) {
                const Vec2 ab = disks[b].centre - disks[a].centre;
                const double dist = norm(ab);
                const double ra = disks[a].radius + r, rb = disks[b].radius + r;
                if (dist >= ra + rb || dist <= std::abs(ra - rb))
                    continue;
                // Intersection of the circles of radius ra about a and rb about b.
                const double along = (ra * ra - rb * rb + dist * dist) / (2.0 * dist);
                const double h2 = ra * ra - along * along;
                if (h2 <= 0.0)
                    continue;
                const Vec2 e = ab / dist;
                for (double side : {1.0, -1.0}) {
                    const Vec2 p = disks[a].centre + along * e + side * std::sqrt(h2) * perp(e);
                    if (norm(p) >= best_distance)
                        continue;
                    bool feasible = true;
                    for (std::size_t q = 0; q < disks.size() && feasible; ++q)
                        if (q != a && q != b &&
                            norm(p - disks[q].centre) - disks[q].radius - r < min_gap)
                            feasible = false;
                    if (feasible) {
                        best_distance = norm(p);
                        best = p;
                    }
                }
            }
        }
        if (!std::isfinite(best_distance))
            throw std::runtime_error("tangent_cluster: no spot for a disk");
        disks.push_back({best, r});
    }
    return disks;
}

// `count` radii drawn uniformly in [r_min, r_max].
inline std::vector<double> uniform_radii(std::size_t count, double r_min, double r_max,
                                         std::uint64_t seed) {
    Random rng(seed);
    std::vector<double> radii(count);
    for (auto& r : radii)
        r = rng.uniform(r_min, r_max);
    return radii;
}

inline Particles make_particles(const std::vector<Disk>& disks, double density, double thickness) {
    Particles particles;
    for (const auto& d : disks)
        particles.add(d.centre, d.radius, density, thickness);
    return particles;
}

// Random velocities (components uniform in [-speed, speed]) and spins (uniform in
// [-speed / r, speed / r]).
inline void randomize_velocities(Particles& p, double speed, std::uint64_t seed) {
    Random rng(seed);
    for (std::size_t k = 0; k < p.size(); ++k) {
        p.velocity[k] = {rng.uniform(-speed, speed), rng.uniform(-speed, speed)};
        p.spin[k] = rng.uniform(-speed, speed) / p.radius[k];
    }
}

// Removes the rigid-body part of the velocity field: total linear and angular momentum
// become zero (to round-off).
inline void remove_rigid_motion(Particles& p) {
    double mass = 0.0;
    Vec2 momentum{}, centre{};
    for (std::size_t k = 0; k < p.size(); ++k) {
        mass += p.mass[k];
        momentum += p.mass[k] * p.velocity[k];
        centre += p.mass[k] * p.position[k];
    }
    centre = centre / mass;
    for (auto& v : p.velocity)
        v -= momentum / mass;
    double angular = 0.0, inertia = 0.0;
    for (std::size_t k = 0; k < p.size(); ++k) {
        const Vec2 r = p.position[k] - centre;
        angular += p.mass[k] * cross(r, p.velocity[k]) + p.inertia[k] * p.spin[k];
        inertia += p.mass[k] * norm_squared(r) + p.inertia[k];
    }
    const double omega = angular / inertia;
    for (std::size_t k = 0; k < p.size(); ++k) {
        p.velocity[k] -= omega * perp(p.position[k] - centre);
        p.spin[k] -= omega;
    }
}

// Strain energy of the intact bonds' springs: F_n^2/2k_n + F_s^2/2k_s + M^2/2k_theta.
inline double bond_spring_energy(const Bonds& bonds) {
    double energy = 0.0;
    for (const auto& b : bonds)
        if (b.intact)
            energy += b.normal_force * b.normal_force / (2.0 * b.normal_stiffness) +
                      b.shear_force * b.shear_force / (2.0 * b.shear_stiffness) +
                      b.moment * b.moment / (2.0 * b.rotational_stiffness);
    return energy;
}

// The energy the leapfrog scheme conserves exactly for a linear undamped system:
// (1/2) v(n-1/2) M v(n+1/2) + U(x_n). `before` holds the velocities and spins before the
// step, `after` the particles after it; U comes from the bond forces of that step.
inline double leapfrog_kinetic_energy(const Particles& before, const Particles& after) {
    double energy = 0.0;
    for (std::size_t k = 0; k < after.size(); ++k)
        energy += 0.5 * after.mass[k] * dot(before.velocity[k], after.velocity[k]) +
                  0.5 * after.inertia[k] * before.spin[k] * after.spin[k];
    return energy;
}

} // namespace hfdem::test
