#pragma once

#include "core/vec2.hpp"

#include <cstdint>
#include <optional>
#include <vector>

namespace hfdem {

// The values are the codes the snapshot files carry (0 tensile, 1 shear; 0 tension,
// 1 shear), the names (crack_mode_name, failure_criterion_name) cracks.csv's labels, and
// the checkpoints store the values: never renumber.
enum class CrackMode : std::uint8_t { tensile = 0, shear = 1 };
// Which spring failed: the normal spring in tension (E9) or the shear spring (E10).
enum class FailureCriterion : std::uint8_t { tension = 0, shear = 1 };

const char* crack_mode_name(CrackMode mode);
const char* failure_criterion_name(FailureCriterion criterion);

// One microcrack: a broken bond (spec section 3).
struct Crack {
    std::int64_t step = 0;
    double time = 0.0;
    Vec2 position;            // contact point, r_i / (r_i + r_j) of the way from i to j
    double orientation = 0.0; // angle of the crack line from +x, rad (perpendicular to n)
    double length = 0.0;      // D
    CrackMode mode = CrackMode::tensile;
    FailureCriterion criterion = FailureCriterion::tension;
    double normal_stress = 0.0; // sigma at failure, compression positive
    double shear_stress = 0.0;  // tau at failure
    double energy = 0.0;        // E_k (E12), J
    std::int32_t particle_i = 0;
    std::int32_t particle_j = 0;
    std::int32_t bond = 0;
    double borehole_pressure = 0.0; // Pa, 0 when there is no fluid
};

using CrackCatalogue = std::vector<Crack>;

struct BondStrength {
    double tensile; // sigma_c
    double shear;   // tau_c
};

// E9 / E10: which criterion fires for a bond whose springs carry the normal force F_n
// (compression positive) and the shear force F_s over the cross-section `area`, if
// any. Tension is tested first; compression never breaks a bond. The stresses
// sigma = F_n / A and tau = F_s / A are compared as -F_n >= sigma_c A and
// |F_s| >= tau_c A: the step loop tests every bond, and a multiplication costs a
// fraction of a division.
std::optional<FailureCriterion> failure_criterion(double normal_force, double shear_force,
                                                  double area, const BondStrength& strength);

// E11: the crack's mode from the stress state at failure.
CrackMode classify_crack(double sigma, double tau);

// E12: strain energy held by the normal and shear springs.
double crack_energy(double normal_force, double shear_force, double normal_stiffness,
                    double shear_stiffness);

} // namespace hfdem
