#include "mechanics/stable_time_step.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hfdem {

namespace {
// Row sums of one particle's translational and rotational degrees of freedom.
struct RowBounds {
    double stiffness_translation = 0.0;
    double damping_translation = 0.0;
    double stiffness_rotation = 0.0;
    double damping_rotation = 0.0;
    // The translational dashpots of the semi-implicit scheme: normal and f_t x shear on
    // the translations only (dashpot_split). The 2 x 2 blocks C_n n n^T + f_t C_s s s^T
    // have norm max(C_n, f_t C_s): block Gershgorin needs no sqrt 2.
    double split_damping_translation = 0.0;
};

double mode_limit(double w2, double g) {
    if (w2 <= 0.0)
        return g > 0.0 ? 2.0 / g : std::numeric_limits<double>::infinity();
    return (std::sqrt(g * g + 4.0 * w2) - g) / w2;
}

// Adds coupling c's contribution to the rows of particle `self` whose partner is
// `other` (mass/inertia of the partner infinite for a wall).
void add_rows(RowBounds& rows, const CouplingStiffness& c, double m_self, double j_self,
              double m_other, double j_other, double lever_self, double lever_other) {
    const double inv_m = 1.0 / m_self;
    const double inv_j = 1.0 / j_self;
    const double cross_m = std::isfinite(m_other) ? 1.0 / std::sqrt(m_self * m_other) : 0.0;
    const double cross_j = std::isfinite(j_other) ? 1.0 / std::sqrt(j_self * j_other) : 0.0;
    const double cross_mj_self = 1.0 / std::sqrt(m_self * j_self);
    const double cross_mj_other = std::isfinite(j_other) ? 1.0 / std::sqrt(m_self * j_other) : 0.0;
    const double cross_jm_other = std::isfinite(m_other) ? 1.0 / std::sqrt(j_self * m_other) : 0.0;
    // Translation row: normal and shear springs in 2D components (|n_x| + |n_y| <= sqrt 2
    // is absorbed by taking max(k_n, k_s) for the full 2 x 2 block), plus the shear
    // force's coupling to both spins through the levers.
    const double k_t = std::max(c.normal_stiffness, c.shear_stiffness);
    const double c_t = std::max(c.normal_damping, c.shear_damping);
    rows.stiffness_translation +=
        k_t * (inv_m + cross_m) * std::sqrt(2.0) +
        c.shear_stiffness * (lever_self * cross_mj_self + lever_other * cross_mj_other);
    const DashpotSplit split = dashpot_split(c.normal_damping, c.shear_damping);
    rows.split_damping_translation +=
        std::max(c.normal_damping, split.translation * c.shear_damping) * (inv_m + cross_m);
    rows.damping_translation +=
        c_t * (inv_m + cross_m) * std::sqrt(2.0) +
        c.shear_damping * (lever_self * cross_mj_self + lever_other * cross_mj_other);
    // Rotation row: shear spring through the levers, rotational spring, and the
    // coupling to the translations of both particles.
    const double lever2 = lever_self * lever_self;
    const double lever_ab = lever_self * lever_other;
    rows.stiffness_rotation +=
        (c.shear_stiffness * lever2 + c.rotational_stiffness) * inv_j +
        (c.shear_stiffness * lever_ab + c.rotational_stiffness) * cross_j +
        c.shear_stiffness * lever_self * (cross_mj_self + cross_jm_other) * std::sqrt(2.0);
    rows.damping_rotation +=
        c.shear_damping * lever2 * inv_j + c.shear_damping * lever_ab * cross_j +
        c.shear_damping * lever_self * (cross_mj_self + cross_jm_other) * std::sqrt(2.0);
}
} // namespace

double stable_time_step(const Particles& particles, const std::vector<CouplingStiffness>& couplings,
                        DashpotScheme scheme) {
    std::vector<RowBounds> rows(particles.size());
    const double infinite = std::numeric_limits<double>::infinity();
    for (const auto& c : couplings) {
        const auto i = static_cast<std::size_t>(c.i);
        if (c.j < 0) {
            add_rows(rows[i], c, particles.mass[i], particles.inertia[i], infinite, infinite,
                     c.lever_i, 0.0);
            continue;
        }
        const auto j = static_cast<std::size_t>(c.j);
        add_rows(rows[i], c, particles.mass[i], particles.inertia[i], particles.mass[j],
                 particles.inertia[j], c.lever_i, c.lever_j);
        add_rows(rows[j], c, particles.mass[j], particles.inertia[j], particles.mass[i],
                 particles.inertia[i], c.lever_j, c.lever_i);
    }
    double dt = infinite;
    for (const auto& r : rows) {
        switch (scheme) {
        case DashpotScheme::lagged:
            dt = std::min(dt, mode_limit(r.stiffness_translation, r.damping_translation));
            dt = std::min(dt, mode_limit(r.stiffness_rotation, r.damping_rotation));
            break;
        case DashpotScheme::semi_implicit:
            dt = std::min(dt, mode_limit(r.stiffness_translation, r.split_damping_translation));
            dt = std::min(dt, mode_limit(r.stiffness_rotation, 0.0));
            break;
        case DashpotScheme::pairwise_implicit: // no dashpot limits the step
            dt = std::min(dt, mode_limit(r.stiffness_translation, 0.0));
            dt = std::min(dt, mode_limit(r.stiffness_rotation, 0.0));
            break;
        }
    }
    return dt;
}

} // namespace hfdem
