#include "fracture/crack.hpp"

#include <cmath>

namespace hfdem {

const char* crack_mode_name(CrackMode mode) {
    return mode == CrackMode::tensile ? "tensile" : "shear";
}

const char* failure_criterion_name(FailureCriterion criterion) {
    return criterion == FailureCriterion::tension ? "tension" : "shear";
}

std::optional<FailureCriterion> failure_criterion(double normal_force, double shear_force,
                                                  double area, const BondStrength& strength) {
    // Both tests evaluated in full and joined without short-circuit: the sign of F_n
    // follows no pattern a branch predictor learns, and the step loop asks every bond.
    const bool tension =
        static_cast<bool>(static_cast<int>(normal_force < 0.0) &
                          static_cast<int>(-normal_force >= strength.tensile * area)); // E9
    const bool shear = std::abs(shear_force) >= strength.shear * area;                 // E10
    if (!(tension || shear))
        return std::nullopt;
    return tension ? FailureCriterion::tension : FailureCriterion::shear;
}

CrackMode classify_crack(double sigma, double tau) {
    // E11: tensile only under tension with |tau / sigma| <= 1.
    if (sigma < 0.0 && std::abs(tau) <= std::abs(sigma))
        return CrackMode::tensile;
    return CrackMode::shear;
}

double crack_energy(double normal_force, double shear_force, double normal_stiffness,
                    double shear_stiffness) {
    return normal_force * normal_force / (2.0 * normal_stiffness) +
           shear_force * shear_force / (2.0 * shear_stiffness); // E12
}

} // namespace hfdem
