#include "mechanics/spectral_time_step.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace hfdem {

namespace {

// Generalised coordinates per particle: x, y, rotation (3 per particle), scaled by
// M^-1/2, so that the operator below is A = M^-1/2 K M^-1/2.
struct ScaledStiffness {
    const Particles& particles;
    const std::vector<CouplingStiffness>& couplings;
    std::vector<double> inverse_root_mass; // per coordinate

    ScaledStiffness(const Particles& p, const std::vector<CouplingStiffness>& c)
        : particles(p), couplings(c), inverse_root_mass(3 * p.size()) {
        for (std::size_t k = 0; k < p.size(); ++k) {
            inverse_root_mass[3 * k] = inverse_root_mass[3 * k + 1] = 1.0 / std::sqrt(p.mass[k]);
            inverse_root_mass[3 * k + 2] = 1.0 / std::sqrt(p.inertia[k]);
        }
    }

    // out = A in. The coupling's energy is k_n dn^2 / 2 + k_s ds^2 / 2 + k_r dr^2 / 2 with
    // dn = (u_j - u_i) . n, ds = (u_j - u_i) . s - (l_i r_i + l_j r_j), dr = r_j - r_i
    // (the kinematics of E5-E7 and E13 linearised; a wall is a fixed i, the particle j).
    void apply(const std::vector<double>& in, std::vector<double>& out,
               std::vector<double>& scaled) const {
        for (std::size_t q = 0; q < in.size(); ++q)
            scaled[q] = inverse_root_mass[q] * in[q];
        std::fill(out.begin(), out.end(), 0.0);
        for (const CouplingStiffness& c : couplings) {
            const Vec2 n = c.normal, s = perp(n);
            const bool wall = c.j < 0;
            // For a wall the particle is c.i, with its lever in lever_i: it plays j.
            const std::size_t pj = 3 * static_cast<std::size_t>(wall ? c.i : c.j);
            const double lj = wall ? c.lever_i : c.lever_j;
            const Vec2 uj{scaled[pj], scaled[pj + 1]};
            const double rj = scaled[pj + 2];
            Vec2 ui{0.0, 0.0};
            double ri = 0.0, li = 0.0;
            std::size_t pi = 0;
            if (!wall) {
                pi = 3 * static_cast<std::size_t>(c.i);
                ui = {scaled[pi], scaled[pi + 1]};
                ri = scaled[pi + 2];
                li = c.lever_i;
            }
            const Vec2 du = uj - ui;
            const double fn = c.normal_stiffness * dot(du, n);
            const double fs = c.shear_stiffness * (dot(du, s) - (li * ri + lj * rj));
            const double fr = c.rotational_stiffness * (rj - ri);
            const Vec2 f = fn * n + fs * s; // dE/du_j
            out[pj] += f.x;
            out[pj + 1] += f.y;
            out[pj + 2] += -lj * fs + fr;
            if (!wall) {
                out[pi] -= f.x;
                out[pi + 1] -= f.y;
                out[pi + 2] += -li * fs - fr;
            }
        }
        for (std::size_t q = 0; q < out.size(); ++q)
            out[q] *= inverse_root_mass[q];
    }
};

double dot_product(const std::vector<double>& a, const std::vector<double>& b) {
    double sum = 0.0;
    for (std::size_t q = 0; q < a.size(); ++q)
        sum += a[q] * b[q];
    return sum;
}

// The top eigenpair of the k x k tridiagonal matrix (alpha, beta): its eigenvalue and
// the last component of its unit eigenvector (for the residual |beta_k y_k|).
std::pair<double, double> top_ritz_pair(const std::vector<double>& alpha,
                                        const std::vector<double>& beta) {
    const auto k = static_cast<Eigen::Index>(alpha.size());
    Eigen::MatrixXd t = Eigen::MatrixXd::Zero(k, k);
    for (Eigen::Index q = 0; q < k; ++q) {
        t(q, q) = alpha[static_cast<std::size_t>(q)];
        if (q + 1 < k)
            t(q, q + 1) = t(q + 1, q) = beta[static_cast<std::size_t>(q)];
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(t);
    return {solver.eigenvalues()(k - 1), solver.eigenvectors()(k - 1, k - 1)};
}

} // namespace

SpectralBound spectral_stiffness_bound(const Particles& particles,
                                       const std::vector<CouplingStiffness>& couplings,
                                       int max_iterations, double relative_tolerance) {
    SpectralBound bound;
    const std::size_t n = 3 * particles.size();
    if (n == 0 || couplings.empty())
        return bound;
    const ScaledStiffness a(particles, couplings);
    // A fixed pseudo-random start (a 64-bit linear congruential sequence): it has a
    // component along the top eigenvector, which a smooth start might not.
    std::vector<double> v(n), previous(n, 0.0), w(n), scratch(n);
    std::uint64_t state = 0x9E3779B97F4A7C15ull;
    for (double& x : v) {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        x = static_cast<double>(state >> 11) * 0x1.0p-53 - 0.5;
    }
    const double norm0 = std::sqrt(dot_product(v, v));
    for (double& x : v)
        x /= norm0;
    // Lanczos without reorthogonalisation: the top Ritz value converges first, and lost
    // orthogonality only repeats converged values. Ritz values lie within the spectrum;
    // the residual |beta_k y_k| bounds the distance of the top one to an eigenvalue.
    std::vector<double> alpha, beta;
    double beta_previous = 0.0, last_ritz = 0.0;
    for (int k = 0; k < max_iterations; ++k) {
        a.apply(v, w, scratch);
        const double alpha_k = dot_product(w, v);
        for (std::size_t q = 0; q < n; ++q)
            w[q] -= alpha_k * v[q] + beta_previous * previous[q];
        const double beta_k = std::sqrt(dot_product(w, w));
        alpha.push_back(alpha_k);
        const auto [ritz, last_component] = top_ritz_pair(alpha, beta);
        bound.iterations = k + 1;
        bound.ritz_value = ritz;
        bound.residual = std::abs(beta_k * last_component);
        const bool converged = k > 4 && std::abs(ritz - last_ritz) <= relative_tolerance * ritz &&
                               bound.residual <= 10.0 * relative_tolerance * ritz;
        if (converged || beta_k <= 1e-14 * std::abs(ritz))
            break;
        last_ritz = ritz;
        beta.push_back(beta_k);
        previous.swap(v);
        for (std::size_t q = 0; q < n; ++q)
            v[q] = w[q] / beta_k;
        beta_previous = beta_k;
    }
    bound.largest_eigenvalue = bound.ritz_value + bound.residual;
    return bound;
}

double spectral_time_step(const Particles& particles,
                          const std::vector<CouplingStiffness>& couplings, double row_sum_step) {
    const SpectralBound bound = spectral_stiffness_bound(particles, couplings);
    if (!(bound.largest_eigenvalue > 0.0))
        return row_sum_step;
    return std::max(row_sum_step, 2.0 / std::sqrt(bound.largest_eigenvalue));
}

} // namespace hfdem
