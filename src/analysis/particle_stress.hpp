#pragma once

// Stress per particle (spec section 11, E21) and principal stresses. Analysis only: reads
// the engine's records, never changes them. docs/stress-maps.md has the derivation.

#include "core/vec2.hpp"
#include "model/bonds.hpp"
#include "model/contacts.hpp"
#include "model/walls.hpp"

#include <span>
#include <vector>

namespace hfdem {

class Simulation;

// A 2D stress tensor in Pa, COMPRESSION POSITIVE (spec section 1, like F_n of the bond
// records): a particle squeezed along x has sxx > 0. The shear component follows the same
// convention, i.e. it is minus the tension-positive (continuum-mechanics) sigma_xy: the
// tensor as a whole is the negative of the tension-positive one.
struct StressTensor {
    double sxx = 0.0;
    double syy = 0.0;
    double sxy = 0.0;
};

// Principal stresses of a StressTensor, compression positive: sigma_1 >= sigma_2, so
// sigma_1 is the MOST COMPRESSIVE principal stress (the rock-mechanics convention).
// `angle_rad` is the angle of sigma_1's direction from +x, counter-clockwise, in
// (-pi/2, pi/2] rad (x 180/pi for degrees); 0 for an isotropic tensor.
struct Principal {
    double sigma_1 = 0.0;
    double sigma_2 = 0.0;
    double angle_rad = 0.0;
};

Principal principal_stresses(const StressTensor& s);

// E21: the tensor one bond or contact (or wall contact) contributes, before the factor
// 1/2 of the particle sum. `n` is the unit centre line (either sense gives the same
// tensor), F_n the spring normal force (compression positive), F_s the spring shear
// force in the engine's convention (-F_s s acts on the particle n points to), D the width
// and t the thickness:
//   sxx = (F_n nx^2 + 2 F_s nx ny) / (D t),  syy = (F_n ny^2 - 2 F_s nx ny) / (D t),
//   sxy = (F_n nx ny - F_s (nx^2 - ny^2)) / (D t).
StressTensor interaction_stress(Vec2 n, double normal_force, double shear_force, double width,
                                double thickness);

// What particle_stresses reads: the particles and the interaction records, as plain
// spans (tests build them by hand). Bonds count whether intact or broken (a broken
// record is the pair's frictional contact, with its own spring forces); wall contacts
// use the wall's inward normal and the mirror half-bond width D = 2 r (spec section 4).
struct ParticleStressInputs {
    std::span<const Vec2> position;
    std::span<const double> radius;
    std::span<const Bond> bonds;
    std::span<const Contact> contacts;
    std::span<const WallContact> wall_contacts;
    double thickness = 1.0; // t, m
    // Factor on the shear-spring term of E21. 1 (default) is the spec's E21, the source's
    // rotation of the bond stress state (sigma, tau). 0.5 weighs the shear force as the
    // Love-Weber mean stress (sum of sym(f (x) l)) does: the spec's weight overstates the
    // deviator of a packing under unequal stresses (docs/stress-maps.md: by 37-39 % in the
    // Kirsch test). Not a spec parameter: for comparisons only.
    double shear_weight = 1.0;
};

// Per particle, half the sum of E21 over its bonds, contacts and wall contacts, from the
// spring forces only (no dashpots, no fluid forces: the effective stress). Records with
// zero normal and shear force add nothing. The centre line is taken from `position`.
// Throws std::invalid_argument when the spans disagree in size, a record names a
// particle out of range, or a loaded pair's centres coincide (no centre line).
std::vector<StressTensor> particle_stresses(const ParticleStressInputs& inputs);

// The same for the engine's current state: its particles, bonds(), contacts() and
// wall_contacts(), with the rock's thickness. The records hold the spring forces of the
// last force evaluation (evaluated at the positions one step earlier; the centre lines
// have turned by far less than the forces' own accuracy since).
std::vector<StressTensor> particle_stresses(const Simulation& simulation,
                                            double shear_weight = 1.0);

} // namespace hfdem
