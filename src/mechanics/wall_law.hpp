#pragma once

// A particle against a rigid wall: the mirror half-bond of spec section 4. Its springs
// (below) and its force law (evaluate_wall_contact, the frictional contact law of
// contact_law.hpp with the wall as an infinitely heavy particle i at rest).

#include "mechanics/stable_time_step.hpp"
#include "model/material.hpp"
#include "model/walls.hpp"

namespace hfdem {

// The springs of a new wall contact of `particle` (of mass `mass`) on `side`: L = r,
// D = 2r, k_n = E* (2 r t) / r with E* = [(1 - nu_p^2)/E_p + (1 - nu_w^2)/E_w]^-1,
// k_s = alpha k_n, dashpots of E13 with m_ij = 2 m_i (the mirror particle's pair mass).
WallContact make_wall_contact(int particle, WallSide side, double mass, const RockMaterial& rock,
                              const WallMaterial& wall, const DampingParameters& damping);

// The contact's springs and dashpots as the time-step estimate sees them: the wall is
// j = -1 (infinite mass), the shear force's lever about the particle is its radius.
CouplingStiffness time_step_coupling(const WallContact& contact, double radius);

} // namespace hfdem
