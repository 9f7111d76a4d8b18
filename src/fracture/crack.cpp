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
    if (normal_force < 0.0 && -normal_force >= strength.tensile * area) // E9
        return FailureCriterion::tension;
    if (std::abs(shear_force) >= strength.shear * area) // E10
        return FailureCriterion::shear;
    return std::nullopt;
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
