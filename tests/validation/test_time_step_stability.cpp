// Is the automatic step stable_time_step() really stable? The one-step map of the real
// step() is linearised about a rest state by finite differences, and its spectral
// radius is computed with Eigen.
//
// State z: positions (2N), rotations (N), velocities (2N), spins (N), and each bond's
// shear force and moment (2B): everything step() carries from one step to the next
// (the normal force is of total form, a function of the positions).
//
// Known neutral part. Rigid translations and the rigid rotation of the positions are
// force-free, the rotations theta enter no force at all, and rigid velocity fields
// (translation, and rotation with v = Omega z x (x - c), omega = Omega) are force-free
// too. They span an invariant subspace S (dimension N + 6) on which the map has the
// eigenvalue 1 exactly, with 2 x 2 Jordan blocks (x += dt v). Finite differences of a
// Jordan block give eigenvalues 1 +- sqrt(noise), so the spectrum is computed as
// {1 on S} + eig(Q2^T J Q2), Q2 an orthonormal basis of the complement of S (the
// quotient map; S invariant makes this exact). The invariance is checked.

#include "core/constants.hpp"
#include "mechanics_clusters.hpp"
#include "simulation/simulation.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <gtest/gtest.h>
#include <stdexcept>
#include <vector>

using namespace hfdem;
using namespace hfdem::test;

namespace {

constexpr double density = 2620.0;
constexpr double thickness = 1.0;
constexpr double stability_tolerance = 1e-9; // spectral radius <= 1 + this

MechanicsParameters parameters(double beta, DashpotScheme scheme,
                               DashpotSweep sweep = DashpotSweep::symmetric) {
    MechanicsParameters p;
    p.damping.beta = beta;
    p.damping.scheme = scheme;
    p.damping.sweep = sweep;
    p.rock.tensile_strength = 1e30; // perturbations must not break bonds
    p.rock.shear_strength = 1e30;
    return p;
}

std::vector<double> state_of(const Simulation& sim) {
    const Particles& p = sim.particles();
    std::vector<double> z;
    for (const auto& x : p.position) {
        z.push_back(x.x);
        z.push_back(x.y);
    }
    z.insert(z.end(), p.rotation.begin(), p.rotation.end());
    for (const auto& v : p.velocity) {
        z.push_back(v.x);
        z.push_back(v.y);
    }
    z.insert(z.end(), p.spin.begin(), p.spin.end());
    for (const auto& b : sim.bonds())
        z.push_back(b.shear_force);
    for (const auto& b : sim.bonds())
        z.push_back(b.moment);
    return z;
}

void set_state(Simulation& sim, const std::vector<double>& z) {
    Particles& p = sim.particles();
    const std::size_t n = p.size(), nb = sim.bonds().size();
    std::size_t q = 0;
    for (std::size_t k = 0; k < n; ++k, q += 2)
        p.position[k] = {z[q], z[q + 1]};
    for (std::size_t k = 0; k < n; ++k)
        p.rotation[k] = z[q++];
    for (std::size_t k = 0; k < n; ++k, q += 2)
        p.velocity[k] = {z[q], z[q + 1]};
    for (std::size_t k = 0; k < n; ++k)
        p.spin[k] = z[q++];
    for (std::size_t k = 0; k < nb; ++k)
        sim.bonds()[k].shear_force = z[q++];
    for (std::size_t k = 0; k < nb; ++k)
        sim.bonds()[k].moment = z[q++];
}

// The three test clusters (15 disks, bonded where they touch, 0.05 mm apart at least):
// "a 0.5 mm disk among 2.5 mm ones" (every third disk 0.5 mm, the others 1.5-2.5 mm),
// model A's uniform 0.5-2.5 mm and model B's uniform 0.5-1.0 mm.
std::vector<Disk> model_a_small_among_large() {
    std::vector<double> radii = uniform_radii(15, 1.5e-3, 2.5e-3, 51);
    for (std::size_t k = 2; k < radii.size(); k += 3)
        radii[k] = 0.5e-3;
    return tangent_cluster(radii, 0.05e-3);
}
std::vector<Disk> model_a_uniform() {
    return tangent_cluster(uniform_radii(15, 0.5e-3, 2.5e-3, 52), 0.05e-3);
}
std::vector<Disk> model_b_uniform() {
    return tangent_cluster(uniform_radii(15, 0.5e-3, 1.0e-3, 53), 0.05e-3);
}

// A bonded cluster at rest, contact lists built.
struct Cluster {
    Simulation rest;
    double r_min;
};

Cluster make_cluster(const std::vector<Disk>& disks, double beta, double skin = 0.25e-3,
                     DashpotScheme scheme = DashpotScheme::lagged,
                     TimeStepEstimate step_estimate = TimeStepEstimate::row_sum,
                     DashpotSweep sweep = DashpotSweep::symmetric, double stiffness_ratio = 0.55,
                     double bond_gap = 1e-9) {
    MechanicsParameters params = parameters(beta, scheme, sweep);
    params.neighbour_skin = skin;
    params.step_estimate = step_estimate;
    params.rock.stiffness_ratio = stiffness_ratio;
    Simulation sim(make_particles(disks, density, thickness), Walls{}, params);
    sim.bond_touching_pairs(bond_gap);
    sim.stable_time_step(); // builds the neighbour and contact lists once
    double r_min = 1e9;
    for (const auto& d : disks)
        r_min = std::min(r_min, d.radius);
    return {std::move(sim), r_min};
}

// Perturbation size of each state component, also the units of the scaled state.
std::vector<double> scales(const Cluster& c, double dt) {
    const double dx = 5e-7; // m; Richardson-extrapolated central differences below
    const std::size_t n = c.rest.particles().size();
    std::vector<double> s;
    s.insert(s.end(), 2 * n, dx);
    s.insert(s.end(), n, dx / c.r_min);
    s.insert(s.end(), 2 * n, dx / dt);
    s.insert(s.end(), n, dx / (dt * c.r_min));
    for (const auto& b : c.rest.bonds())
        s.push_back(b.shear_stiffness * dx);
    for (const auto& b : c.rest.bonds())
        s.push_back(b.rotational_stiffness * dx / c.r_min);
    return s;
}

// Jacobian of one step() at the rest state, in scaled coordinates:
// J(i, k) = dG_i/dz_k * s_k / s_i, from (4 D(h) - D(2h)) / 3 with central differences D
// (error O(h^4); the map is linear in all but the positions anyway).
Eigen::MatrixXd jacobian(const Cluster& c, double dt) {
    const std::vector<double> z0 = state_of(c.rest);
    const std::vector<double> s = scales(c, dt);
    const auto m = static_cast<Eigen::Index>(z0.size());
    Eigen::MatrixXd J(m, m);
    const auto image = [&](std::size_t k, double h) {
        Simulation sim = c.rest;
        sim.set_time_step(dt);
        std::vector<double> z = z0;
        z[k] += h * s[k];
        set_state(sim, z);
        sim.step();
        return state_of(sim);
    };
    for (std::size_t k = 0; k < z0.size(); ++k) {
        const auto p1 = image(k, 1.0), m1 = image(k, -1.0), p2 = image(k, 2.0), m2 = image(k, -2.0);
        for (std::size_t i = 0; i < z0.size(); ++i) {
            const double d1 = (p1[i] - m1[i]) / 2.0, d2 = (p2[i] - m2[i]) / 4.0;
            J(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) =
                (4.0 * d1 - d2) / 3.0 / s[i];
        }
    }
    return J;
}

// Orthonormal basis of S (first N + 6 columns of Q) and of its complement.
Eigen::MatrixXd neutral_basis(const Cluster& c, double dt) {
    const Particles& p = c.rest.particles();
    const std::vector<double> s = scales(c, dt);
    const auto n = static_cast<Eigen::Index>(p.size());
    const Eigen::Index m = static_cast<Eigen::Index>(s.size());
    Vec2 centre{};
    for (const auto& x : p.position)
        centre += x;
    centre = centre / static_cast<double>(n);
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(m, n + 6);
    const Eigen::Index theta0 = 2 * n, v0 = 3 * n, w0 = 5 * n;
    for (Eigen::Index k = 0; k < n; ++k) {
        const Vec2 r = p.position[static_cast<std::size_t>(k)] - centre;
        S(2 * k, 0) = 1.0 / s[0]; // translation of the positions
        S(2 * k + 1, 1) = 1.0 / s[0];
        S(2 * k, 2) = -r.y / s[0]; // rotation of the positions
        S(2 * k + 1, 2) = r.x / s[0];
        S(theta0 + k, 3 + k) = 1.0; // each rotation angle
        S(v0 + 2 * k, n + 3) = 1.0; // translation velocity
        S(v0 + 2 * k + 1, n + 4) = 1.0;
        S(v0 + 2 * k, n + 5) = -r.y; // rigid rotation velocity and spin
        S(v0 + 2 * k + 1, n + 5) = r.x;
        S(w0 + k, n + 5) = 1.0;
    }
    for (Eigen::Index k = 0; k < n; ++k) // velocities in scaled units
        for (Eigen::Index col = n + 3; col < n + 6; ++col) {
            S(v0 + 2 * k, col) /= s[static_cast<std::size_t>(v0)];
            S(v0 + 2 * k + 1, col) /= s[static_cast<std::size_t>(v0)];
            S(w0 + k, col) /= s[static_cast<std::size_t>(w0 + k)];
        }
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(S);
    return qr.householderQ();
}

struct Spectrum {
    double radius;          // max(1, spectral radius of the quotient map)
    double quotient_radius; // spectral radius of the quotient map
    double invariance;      // |Q2^T J Q1| / |J|: S is invariant when ~ 0
    double raw_radius;      // spectral radius of J itself (Jordan noise included)
};

Spectrum spectrum(const Cluster& c, double dt) {
    const Eigen::MatrixXd J = jacobian(c, dt);
    const Eigen::MatrixXd Q = neutral_basis(c, dt);
    const auto neutral = static_cast<Eigen::Index>(c.rest.particles().size() + 6);
    const Eigen::MatrixXd Q1 = Q.leftCols(neutral), Q2 = Q.rightCols(Q.cols() - neutral);
    const Eigen::MatrixXd quotient = Q2.transpose() * J * Q2;
    const auto radius_of = [](const Eigen::MatrixXd& A) {
        Eigen::EigenSolver<Eigen::MatrixXd> solver(A, false);
        return solver.eigenvalues().cwiseAbs().maxCoeff();
    };
    Spectrum out;
    out.quotient_radius = radius_of(quotient);
    out.radius = std::max(1.0, out.quotient_radius);
    out.invariance = (Q2.transpose() * J * Q1).norm() / J.norm();
    out.raw_radius = radius_of(J);
    return out;
}

bool stable(const Cluster& c, double dt) {
    return spectrum(c, dt).radius <= 1.0 + stability_tolerance;
}

// The largest stable dt, by bisection to a relative 1e-5 from a bracket around `guess`.
double critical_step(const Cluster& c, double guess) {
    double lo = guess, hi = guess;
    if (stable(c, guess)) {
        do {
            lo = hi;
            hi *= 1.5;
        } while (stable(c, hi));
    } else {
        do {
            hi = lo;
            lo /= 1.5;
        } while (!stable(c, lo));
    }
    while (hi - lo > 1e-5 * lo) {
        const double mid = 0.5 * (lo + hi);
        (stable(c, mid) ? lo : hi) = mid;
    }
    return lo;
}

// sqrt(m_min / k_max), the unit of the spec's eigen-analysis figures.
double natural_time(const Cluster& c) {
    const auto& p = c.rest.particles();
    const double m_min = *std::min_element(p.mass.begin(), p.mass.end());
    double k_max = 0.0;
    for (const auto& b : c.rest.bonds())
        k_max = std::max(k_max, b.normal_stiffness);
    return std::sqrt(m_min / k_max);
}

} // namespace

TEST(TimeStep, EqualPairCriticalStepMatchesModalAnalysis) {
    const SingleThread serial;
    // Equal pair r = 1 mm: m = rho pi r^2 t, J = m r^2 / 2, d = 2r, k_n = E_p t (D = L),
    // k_s = alpha k_n, k_theta = E_p t D^3 / (12 L) = k_n r^2 / 3, m_ij = m. The pair's
    // non-rigid motion splits into three decoupled modes (w^2 stiffness, g damping, per
    // unit inertia):
    //   normal xi = d - L0:  m/2 xi'' = -k_n xi - C_n xi'   -> w^2 = 2 k_n / m, g = 2 C_n / m
    //   shear gamma = u - (d/2)(th_i + th_j): gamma'' = -(2/m + d^2/(2J)) (k_s gamma +
    //     C_s gamma') = -(6/m)(...)                         -> w^2 = 6 k_s / m, g = 6 C_s / m
    //   bending psi = th_j - th_i: J psi'' = -2 k_theta psi -> w^2 = 4 k_n / (3 m), g = 0
    // Leapfrog with the dashpot on the lagged velocity, x+ = 2x - x- - h^2 w^2 x
    // - h g (x - x-), is stable iff h^2 w^2 + 2 h g < 4: h_c = (sqrt(g^2 + 4 w^2) - g) / w^2.
    // beta = 0: shear h_c = 2 / sqrt(3.3 k_n/m) = 1.1010 sqrt(m/k_n), the smallest.
    // beta = 1: C_n = 2 sqrt(m k_n), C_s = C_n sqrt(0.55); shear w^2 = 3.3 a^2,
    //   g = 12 sqrt(0.55) a = 8.89944 a (a = sqrt(k_n/m)): h_c = (sqrt(79.2 + 13.2)
    //   - 8.89944) / 3.3 / a = (9.61249 - 8.89944) / 3.3 / a = 0.21608 / a; normal
    //   w^2 = 2 a^2, g = 4 a: h_c = (sqrt(24) - 4) / 2 / a = 0.44949 / a. So 0.21608 sqrt(m/k_n).
    const double r = 1e-3;
    const double m = density * pi * r * r * thickness, kn = 66e9, alpha = 0.55;
    const auto limit = [](double w2, double g) { return (std::sqrt(g * g + 4.0 * w2) - g) / w2; };
    for (double beta : {0.0, 1.0}) {
        const double cn = beta * 2.0 * std::sqrt(m * kn), cs = cn * std::sqrt(alpha);
        const double hand =
            std::min({limit(2.0 * kn / m, 2.0 * cn / m), limit(6.0 * alpha * kn / m, 6.0 * cs / m),
                      limit(4.0 * kn / (3.0 * m), 0.0)});
        EXPECT_NEAR(hand / std::sqrt(m / kn), beta == 0.0 ? 1.10096 : 0.21608, 1e-4);
        const Cluster c = make_cluster({{{0.0, 0.0}, r}, {{2.0 * r, 0.0}, r}}, beta);
        Simulation copy = c.rest;
        const double estimate = copy.stable_time_step();
        const double critical = critical_step(c, 0.5 * hand);
        std::printf("[measured] equal pair beta = %.0f: critical dt %.6e (hand %.6e, rel. "
                    "error %.1e), estimate %.6e = critical / %.3f\n",
                    beta, critical, hand, critical / hand - 1.0, estimate, critical / estimate);
        EXPECT_NEAR(critical / hand, 1.0, 1e-4);
        EXPECT_LE(estimate, critical);
        EXPECT_LE(spectrum(c, estimate).radius, 1.0 + stability_tolerance);
    }
}

namespace {

// Prints and checks one cluster: the estimate is stable, and not absurdly conservative.
void check_cluster(const char* name, const std::vector<Disk>& disks, double spec_figure) {
    const Cluster c = make_cluster(disks, 1.0);
    Simulation copy = c.rest;
    const double estimate = copy.stable_time_step();
    // The same cluster with no unbonded candidate contacts (they are counted as touching
    // by the estimate but do not act at rest).
    Cluster bare = make_cluster(disks, 1.0, 1e-9);
    const double bare_estimate = bare.rest.stable_time_step();
    const Spectrum at_estimate = spectrum(c, estimate);
    const double critical = critical_step(c, estimate);
    const double unit = natural_time(c);
    std::printf("[measured] %s: %zu disks, %zu bonds, %zu candidate contacts\n", name,
                c.rest.particles().size(), c.rest.bonds().size(), c.rest.contacts().size());
    std::printf("[measured]   spectral radius at dt_auto = %.15f (quotient %.3e - 1, raw %.3e "
                "- 1, invariance residual %.1e)\n",
                at_estimate.radius, at_estimate.quotient_radius - 1.0, at_estimate.raw_radius - 1.0,
                at_estimate.invariance);
    std::printf("[measured]   dt_auto = %.4e s = %.4f sqrt(m_min/k_max) (without candidate "
                "contacts %.4e s = %.4f); true critical = %.4e s = %.4f sqrt(m_min/k_max) "
                "(spec's eigen-analysis ~%.3f); critical / dt_auto = %.3f\n",
                estimate, estimate / unit, bare_estimate, bare_estimate / unit, critical,
                critical / unit, spec_figure, critical / estimate);
    EXPECT_LE(at_estimate.radius, 1.0 + stability_tolerance);
    EXPECT_LT(at_estimate.invariance, 1e-9);
    EXPECT_LE(estimate, critical);
    EXPECT_LT(critical / estimate, 5.0) << "the automatic step is too conservative";
}

} // namespace

TEST(TimeStep, AutomaticStepIsStableForModelACluster) {
    const SingleThread serial;
    check_cluster("model A, small among large", model_a_small_among_large(), 0.024);
    check_cluster("model A, uniform 0.5-2.5 mm", model_a_uniform(), 0.024);
}

TEST(TimeStep, AutomaticStepIsStableForModelBCluster) {
    const SingleThread serial;
    check_cluster("model B, uniform 0.5-1.0 mm", model_b_uniform(), 0.05);
}

TEST(TimeStep, RunsAgreeWithTheEigenAnalysis) {
    const SingleThread serial;
    // The real run: random velocities at dt_auto decay (beta = 1); at 1.05 times the
    // critical step of the eigen-analysis they grow without bound.
    const auto disks = model_a_uniform();
    const Cluster c = make_cluster(disks, 1.0);
    Simulation probe = c.rest;
    const double estimate = probe.stable_time_step();
    const double critical = critical_step(c, estimate);
    const auto kinetic_ratio = [&](double dt, int steps) {
        Simulation sim = c.rest;
        randomize_velocities(sim.particles(), 1e-3, 54);
        remove_rigid_motion(sim.particles());
        sim.set_time_step(dt);
        const double e0 = sim.kinetic_energy();
        for (int k = 0; k < steps && sim.kinetic_energy() < 1e6 * e0; ++k)
            sim.step();
        return sim.kinetic_energy() / e0;
    };
    const double at_estimate = kinetic_ratio(estimate, 20000);
    const double beyond = kinetic_ratio(1.05 * critical, 20000);
    std::printf("[measured] KE ratio after the run: %.2e at dt_auto, %.2e at 1.05 x critical\n",
                at_estimate, beyond);
    EXPECT_LT(at_estimate, 1e-3);
    EXPECT_GT(beyond, 1e6);
}

// Semi-implicit dashpots (docs/damping-and-time-step.md): the estimate leaves the
// dashpots out, and the one-step map must be stable there for any damping, where the
// plain scheme is not.

TEST(TimeStepSemiImplicit, EqualPairIsStableAtTheEstimateForAnyDamping) {
    const SingleThread serial;
    // Undamped, the estimate is the lagged scheme's (the shear mode's 2 / sqrt(6 k_s / m)
    // = 1.10096 sqrt(m / k_n) at most); damped, the translations' dashpots set it, and the
    // map must be stable there at any beta while the plain scheme is not.
    const double r = 1e-3;
    const double m = density * pi * r * r * thickness, kn = 66e9;
    const std::vector<Disk> pair{{{0.0, 0.0}, r}, {{2.0 * r, 0.0}, r}};
    for (double beta : {0.0, 1.0, 5.0}) {
        const Cluster semi = make_cluster(pair, beta, 0.25e-3, DashpotScheme::semi_implicit);
        const Cluster lagged = make_cluster(pair, beta);
        Simulation copy = semi.rest, lagged_copy = lagged.rest;
        const double estimate = copy.stable_time_step();
        const double lagged_estimate = lagged_copy.stable_time_step();
        const Spectrum at_estimate = spectrum(semi, estimate);
        const Spectrum lagged_there = spectrum(lagged, estimate);
        std::printf("[measured] equal pair, semi-implicit, beta = %.0f: estimate %.6f sqrt(m/k_n) "
                    "= %.2f x the lagged scheme's, spectral radius there %.15f (the lagged "
                    "scheme's %.6f)\n",
                    beta, estimate / std::sqrt(m / kn), estimate / lagged_estimate,
                    at_estimate.radius, lagged_there.radius);
        EXPECT_LE(estimate / std::sqrt(m / kn), 1.10096);
        EXPECT_LE(at_estimate.radius, 1.0 + stability_tolerance);
        if (beta > 0.0) {
            EXPECT_GT(estimate / lagged_estimate, 2.0);
            EXPECT_GT(lagged_there.radius, 1.01) << "the plain scheme should fail at this step";
        }
    }
}

namespace {

void check_semi_implicit_cluster(const char* name, const std::vector<Disk>& disks) {
    const Cluster lagged = make_cluster(disks, 1.0);
    const Cluster semi = make_cluster(disks, 1.0, 0.25e-3, DashpotScheme::semi_implicit);
    Simulation a = lagged.rest, b = semi.rest;
    const double lagged_estimate = a.stable_time_step();
    const double estimate = b.stable_time_step();
    const Spectrum at_estimate = spectrum(semi, estimate);
    const Spectrum lagged_there = spectrum(lagged, estimate);
    const double critical = critical_step(semi, estimate);
    const double unit = natural_time(semi);
    std::printf("[measured] %s, semi-implicit: dt_auto = %.4e s = %.4f sqrt(m_min/k_max) = "
                "%.2f x the lagged scheme's %.4e s; spectral radius there %.15f (lagged "
                "scheme %.4f); true critical = %.4e s = critical / dt_auto %.3f\n",
                name, estimate, estimate / unit, estimate / lagged_estimate, lagged_estimate,
                at_estimate.radius, lagged_there.radius, critical, critical / estimate);
    EXPECT_LE(at_estimate.radius, 1.0 + stability_tolerance);
    EXPECT_LT(at_estimate.invariance, 1e-9);
    EXPECT_GT(lagged_there.radius, 1.01) << "the plain scheme should fail at this step";
    EXPECT_GT(estimate / lagged_estimate, 3.0) << "the scheme should allow a larger step";
}

} // namespace

TEST(TimeStepSemiImplicit, AutomaticStepIsStableForModelAClusters) {
    const SingleThread serial;
    check_semi_implicit_cluster("model A, small among large", model_a_small_among_large());
    check_semi_implicit_cluster("model A, uniform 0.5-2.5 mm", model_a_uniform());
}

TEST(TimeStepSemiImplicit, AutomaticStepIsStableForModelBCluster) {
    const SingleThread serial;
    check_semi_implicit_cluster("model B, uniform 0.5-1.0 mm", model_b_uniform());
}

namespace {

// x(t) of x'' + g x' + w2 x = 0 from x(0) = x0, x'(0) = v0 (overdamped: g^2 > 4 w2).
double damped_mode(double w2, double g, double x0, double v0, double t) {
    const double root = std::sqrt(g * g - 4.0 * w2);
    const double s1 = 0.5 * (-g + root), s2 = 0.5 * (-g - root);
    const double b = (v0 - s1 * x0) / (s2 - s1), a = x0 - b;
    return a * std::exp(s1 * t) + b * std::exp(s2 * t);
}

struct ModeErrors {
    double normal; // max |numerical - exact| / max |exact| over five slow time constants
    double shear;
};

// An equal bonded pair (r = 1 mm, beta = 1) released at rest in its normal mode
// (stretched) and, separately, in its shear mode (the shear spring pre-loaded): the
// bond's normal stretch and shear spring force against the exact overdamped modes of
// the test above (the slow relaxation a quasi-static run is made of),
//   normal m/2 xi'' = -k_n xi - C_n xi',  shear gamma'' = -(6/m)(k_s gamma + C_s gamma').
ModeErrors pair_mode_errors(DashpotScheme scheme, double dt) {
    const double r = 1e-3;
    const std::vector<Disk> pair{{{0.0, 0.0}, r}, {{2.0 * r, 0.0}, r}};
    const Cluster c = make_cluster(pair, 1.0, 0.25e-3, scheme);
    const Bond bond = c.rest.bonds().front();
    const double m = c.rest.particles().mass[0];
    const double kn = bond.normal_stiffness, ks = bond.shear_stiffness;
    const double cn = bond.normal_damping, cs = bond.shear_damping;
    const auto run = [&](bool shear_mode) {
        Simulation sim = c.rest;
        sim.set_time_step(dt);
        const double xi0 = 1e-7; // m
        if (shear_mode) {
            sim.bonds().front().shear_force = ks * xi0;
        } else {
            sim.particles().position[0].x -= 0.5 * xi0;
            sim.particles().position[1].x += 0.5 * xi0;
        }
        const double w2 = shear_mode ? 6.0 * ks / m : 2.0 * kn / m;
        const double g = shear_mode ? 6.0 * cs / m : 2.0 * cn / m;
        const double slow = 0.5 * (g - std::sqrt(g * g - 4.0 * w2)); // slowest decay rate
        // Both modes start at rest from xi0 (F_s = k_s gamma).
        const double x0 = xi0, v0 = 0.0;
        double worst = 0.0, peak = 0.0;
        while (sim.time() < 5.0 / slow) {
            sim.step();
            const Particles& p = sim.particles();
            const double numerical = shear_mode
                                         ? sim.bonds().front().shear_force / ks
                                         : norm(p.position[1] - p.position[0]) - bond.rest_distance;
            const double exact = damped_mode(w2, g, x0, v0, sim.time());
            worst = std::max(worst, std::abs(numerical - exact));
            peak = std::max(peak, std::abs(exact));
        }
        return worst / peak;
    };
    return {run(false), run(true)};
}

} // namespace

TEST(TimeStepSemiImplicit, PairFollowsTheExactDampedModesToFirstOrder) {
    const SingleThread serial;
    // Both schemes are first order in dt for the dashpots; the semi-implicit one at its
    // own (several times larger) automatic step must stay close to the exact modes,
    // and its error must halve with the step.
    const double r = 1e-3;
    const std::vector<Disk> pair{{{0.0, 0.0}, r}, {{2.0 * r, 0.0}, r}};
    Simulation lagged_probe = make_cluster(pair, 1.0).rest;
    Simulation semi_probe = make_cluster(pair, 1.0, 0.25e-3, DashpotScheme::semi_implicit).rest;
    const double lagged_dt = 0.8 * lagged_probe.stable_time_step();
    const double semi_dt = 0.8 * semi_probe.stable_time_step();
    const ModeErrors lagged = pair_mode_errors(DashpotScheme::lagged, lagged_dt);
    const ModeErrors semi = pair_mode_errors(DashpotScheme::semi_implicit, semi_dt);
    const ModeErrors semi_half = pair_mode_errors(DashpotScheme::semi_implicit, 0.5 * semi_dt);
    const ModeErrors semi_small = pair_mode_errors(DashpotScheme::semi_implicit, lagged_dt);
    std::printf("[measured] pair modes, max error / peak (normal, shear): lagged at its dt_auto "
                "%.2e s: %.3e, %.3e; semi-implicit at its dt_auto %.2e s: %.3e, %.3e; at half "
                "that: %.3e, %.3e; at the lagged dt_auto: %.3e, %.3e\n",
                lagged_dt, lagged.normal, lagged.shear, semi_dt, semi.normal, semi.shear,
                semi_half.normal, semi_half.shear, semi_small.normal, semi_small.shear);
    // At its own step (2.5 times the lagged one) the worst error over the transient is
    // 15 % (normal) and 9 % (shear), 6 % and 3 % at half the step (measured); at the
    // lagged scheme's step it is as accurate as that scheme.
    EXPECT_LT(semi.normal, 0.2);
    EXPECT_LT(semi.shear, 0.15);
    EXPECT_GT(semi.normal / semi_half.normal, 1.8);
    EXPECT_LT(semi.normal / semi_half.normal, 3.0);
    EXPECT_GT(semi.shear / semi_half.shear, 1.8);
    EXPECT_LT(semi.shear / semi_half.shear, 3.0);
    EXPECT_LT(semi_small.normal, 1.5 * lagged.normal);
    EXPECT_LT(semi_small.shear, 1.5 * lagged.shear);
}

// Pairwise-implicit dashpots (docs/damping-and-time-step.md): the springs explicit, each
// pair's dashpots by backward Euler after them. The estimate leaves every dashpot out;
// the one-step map must be stable there at any damping, and the step must be several
// times the semi-implicit scheme's.

TEST(TimeStepPairwiseImplicit, EqualPairIsStableAtTheEstimateForAnyDamping) {
    const SingleThread serial;
    const double r = 1e-3;
    const double m = density * pi * r * r * thickness, kn = 66e9;
    const std::vector<Disk> pair{{{0.0, 0.0}, r}, {{2.0 * r, 0.0}, r}};
    Simulation undamped = make_cluster(pair, 0.0, 0.25e-3, DashpotScheme::pairwise_implicit).rest;
    const double undamped_estimate = undamped.stable_time_step();
    for (double beta : {0.0, 1.0, 5.0}) {
        const Cluster pairwise =
            make_cluster(pair, beta, 0.25e-3, DashpotScheme::pairwise_implicit);
        const Cluster semi = make_cluster(pair, beta, 0.25e-3, DashpotScheme::semi_implicit);
        Simulation copy = pairwise.rest, semi_copy = semi.rest;
        const double estimate = copy.stable_time_step();
        const double semi_estimate = semi_copy.stable_time_step();
        const Spectrum at_estimate = spectrum(pairwise, estimate);
        const Spectrum semi_there = spectrum(semi, estimate);
        std::printf("[measured] equal pair, pairwise-implicit, beta = %.0f: estimate %.6f "
                    "sqrt(m/k_n) = %.2f x the semi-implicit scheme's, spectral radius there "
                    "%.15f (the semi-implicit scheme's %.6f)\n",
                    beta, estimate / std::sqrt(m / kn), estimate / semi_estimate,
                    at_estimate.radius, semi_there.radius);
        // The undamped springs' estimate whatever beta (0.835 sqrt(m/k_n), below the true
        // 1.10096 of the shear mode, TimeStep.EqualPairCriticalStepMatchesModalAnalysis).
        EXPECT_EQ(estimate, undamped_estimate);
        EXPECT_LE(at_estimate.radius, 1.0 + stability_tolerance);
        if (beta > 0.0) {
            EXPECT_GT(semi_there.radius, 1.01) << "the semi-implicit scheme should fail here";
        }
    }
}

namespace {

void check_pairwise_cluster(const char* name, const std::vector<Disk>& disks, double min_gain) {
    const Cluster semi = make_cluster(disks, 1.0, 0.25e-3, DashpotScheme::semi_implicit);
    const Cluster pairwise = make_cluster(disks, 1.0, 0.25e-3, DashpotScheme::pairwise_implicit);
    Simulation a = semi.rest, b = pairwise.rest;
    const double semi_estimate = a.stable_time_step();
    const double estimate = b.stable_time_step();
    const Spectrum at_estimate = spectrum(pairwise, estimate);
    const double critical = critical_step(pairwise, estimate);
    const double unit = natural_time(pairwise);
    std::printf("[measured] %s, pairwise-implicit: dt_auto = %.4e s = %.4f sqrt(m_min/k_max) = "
                "%.2f x the semi-implicit scheme's %.4e s; spectral radius there %.15f; true "
                "critical = %.4e s = critical / dt_auto %.3f\n",
                name, estimate, estimate / unit, estimate / semi_estimate, semi_estimate,
                at_estimate.radius, critical, critical / estimate);
    EXPECT_LE(at_estimate.radius, 1.0 + stability_tolerance);
    EXPECT_LT(at_estimate.invariance, 1e-9);
    EXPECT_LE(estimate, critical);
    EXPECT_GT(estimate / semi_estimate, min_gain) << "the scheme should allow a larger step";
}

} // namespace

// The gain over the semi-implicit step (measured 1.98 and 2.93 on the model A clusters,
// 3.86 on model B's) is the springs' own limit over that of the translational dashpots;
// the true critical step is a further 2.1-3.0 times the estimate.
TEST(TimeStepPairwiseImplicit, AutomaticStepIsStableForModelAClusters) {
    const SingleThread serial;
    check_pairwise_cluster("model A, small among large", model_a_small_among_large(), 1.9);
    check_pairwise_cluster("model A, uniform 0.5-2.5 mm", model_a_uniform(), 2.8);
}

TEST(TimeStepPairwiseImplicit, AutomaticStepIsStableForModelBCluster) {
    const SingleThread serial;
    check_pairwise_cluster("model B, uniform 0.5-1.0 mm", model_b_uniform(), 3.5);
}

TEST(TimeStepPairwiseImplicit, PairFollowsTheExactDampedModesToFirstOrder) {
    const SingleThread serial;
    // First order in dt like the other schemes: at its own automatic step (5.2 times the
    // lagged one) the error over the transient stays bounded (measured 8 % normal, 24 %
    // shear), it halves with the step, and at the lagged scheme's step the scheme is
    // about as accurate as that one (1.2 % and 4.0 % against 4.9 % and 2.0 %).
    const double r = 1e-3;
    const std::vector<Disk> pair{{{0.0, 0.0}, r}, {{2.0 * r, 0.0}, r}};
    Simulation lagged_probe = make_cluster(pair, 1.0).rest;
    Simulation probe = make_cluster(pair, 1.0, 0.25e-3, DashpotScheme::pairwise_implicit).rest;
    const double lagged_dt = 0.8 * lagged_probe.stable_time_step();
    const double dt = 0.8 * probe.stable_time_step();
    const ModeErrors lagged = pair_mode_errors(DashpotScheme::lagged, lagged_dt);
    const ModeErrors own = pair_mode_errors(DashpotScheme::pairwise_implicit, dt);
    const ModeErrors half = pair_mode_errors(DashpotScheme::pairwise_implicit, 0.5 * dt);
    const ModeErrors quarter = pair_mode_errors(DashpotScheme::pairwise_implicit, 0.25 * dt);
    const ModeErrors small = pair_mode_errors(DashpotScheme::pairwise_implicit, lagged_dt);
    std::printf("[measured] pair modes, max error / peak (normal, shear): lagged at its dt_auto "
                "%.2e s: %.3e, %.3e; pairwise-implicit at its dt_auto %.2e s: %.3e, %.3e; at "
                "half: %.3e, %.3e; at a quarter: %.3e, %.3e; at the lagged dt_auto: %.3e, %.3e\n",
                lagged_dt, lagged.normal, lagged.shear, dt, own.normal, own.shear, half.normal,
                half.shear, quarter.normal, quarter.shear, small.normal, small.shear);
    EXPECT_LT(own.normal, 0.5);
    EXPECT_LT(own.shear, 0.5);
    EXPECT_GT(half.normal / quarter.normal, 1.6);
    EXPECT_LT(half.normal / quarter.normal, 2.6);
    EXPECT_GT(half.shear / quarter.shear, 1.6);
    EXPECT_LT(half.shear / quarter.shear, 2.6);
    EXPECT_LT(small.normal, 1.5 * lagged.normal);
    EXPECT_LT(small.shear, 2.5 * lagged.shear);
}

// The spectral estimate ([time] step_estimate = "spectral"): the springs' largest
// eigenvalue by Lanczos iteration, 2 / sqrt(lambda). On the equal pair (nothing but the
// bond) it is the true critical step of the pairwise-implicit scheme, whatever beta.
TEST(TimeStepSpectral, EqualPairEstimateIsTheModalCriticalStep) {
    const SingleThread serial;
    const double r = 1e-3;
    const double m = density * pi * r * r * thickness, kn = 66e9;
    const std::vector<Disk> pair{{{0.0, 0.0}, r}, {{2.0 * r, 0.0}, r}};
    for (double beta : {0.0, 1.0}) {
        const Cluster c = make_cluster(pair, beta, 0.25e-3, DashpotScheme::pairwise_implicit,
                                       TimeStepEstimate::spectral);
        Simulation copy = c.rest;
        const double estimate = copy.stable_time_step();
        const double critical = critical_step(c, 0.9 * estimate);
        std::printf("[measured] equal pair, spectral estimate, beta = %.0f: %.6f sqrt(m/k_n), "
                    "true critical %.6f sqrt(m/k_n)\n",
                    beta, estimate / std::sqrt(m / kn), critical / std::sqrt(m / kn));
        // The shear mode's 1.10096 sqrt(m/k_n) (TimeStep.EqualPairCriticalStepMatches...).
        EXPECT_NEAR(estimate / std::sqrt(m / kn), 1.10096, 2e-4);
        EXPECT_LE(estimate, critical * (1.0 + 1e-4));
        EXPECT_LE(spectrum(c, 0.999 * estimate).radius, 1.0 + stability_tolerance);
    }
}

namespace {

// A packed cluster: the spectral estimate is at least the row-sum one and at most the
// true critical step (candidate contacts count as touching, as in the row sums: the
// step must hold when they close, so it stays below the map of the touching ones).
void check_spectral_cluster(const char* name, const std::vector<Disk>& disks) {
    const Cluster row_sum = make_cluster(disks, 1.0, 0.25e-3, DashpotScheme::pairwise_implicit);
    const Cluster spectral = make_cluster(disks, 1.0, 0.25e-3, DashpotScheme::pairwise_implicit,
                                          TimeStepEstimate::spectral);
    Simulation a = row_sum.rest, b = spectral.rest;
    const double row_sum_estimate = a.stable_time_step();
    const double estimate = b.stable_time_step();
    const double critical = critical_step(spectral, estimate);
    const Spectrum at_estimate = spectrum(spectral, estimate);
    std::printf("[measured] %s: spectral estimate %.4e s = %.3f x the row-sum one; true "
                "critical / spectral estimate %.3f; spectral radius there %.15f\n",
                name, estimate, estimate / row_sum_estimate, critical / estimate,
                at_estimate.radius);
    EXPECT_GE(estimate, row_sum_estimate);
    EXPECT_LE(at_estimate.radius, 1.0 + stability_tolerance);
    EXPECT_LE(estimate, critical);
}

} // namespace

TEST(TimeStepSpectral, ClustersAreStableAtTheEstimate) {
    const SingleThread serial;
    check_spectral_cluster("model A, small among large", model_a_small_among_large());
    check_spectral_cluster("model A, uniform 0.5-2.5 mm", model_a_uniform());
    check_spectral_cluster("model B, uniform 0.5-1.0 mm", model_b_uniform());
}

// The default estimate ("auto") is the spectral one where the damping keeps the springs'
// limit (the pairwise-implicit dashpots in the symmetric sweep) and the row sums
// wherever the dashpots' own limit or the forward sweep's growth could come first.
TEST(TimeStepSpectral, AutomaticEstimateIsSpectralOnlyWhereTheDampingKeepsTheSpringsLimit) {
    const SingleThread serial;
    const auto estimate = [](DashpotScheme scheme, DashpotSweep sweep, TimeStepEstimate kind) {
        Cluster c = make_cluster(model_b_uniform(), 1.0, 0.25e-3, scheme, kind, sweep);
        return c.rest.stable_time_step();
    };
    const DashpotScheme pairwise = DashpotScheme::pairwise_implicit;
    const double spectral = estimate(pairwise, DashpotSweep::symmetric, TimeStepEstimate::spectral);
    const double row_sum = estimate(pairwise, DashpotSweep::symmetric, TimeStepEstimate::row_sum);
    ASSERT_GT(spectral, 1.2 * row_sum); // the two differ, so the checks below can fail
    EXPECT_EQ(estimate(pairwise, DashpotSweep::symmetric, TimeStepEstimate::automatic), spectral);
    EXPECT_EQ(estimate(pairwise, DashpotSweep::forward, TimeStepEstimate::automatic),
              estimate(pairwise, DashpotSweep::forward, TimeStepEstimate::row_sum));
    for (DashpotScheme other : {DashpotScheme::semi_implicit, DashpotScheme::lagged})
        EXPECT_EQ(estimate(other, DashpotSweep::symmetric, TimeStepEstimate::automatic),
                  estimate(other, DashpotSweep::symmetric, TimeStepEstimate::row_sum));
    EXPECT_EQ(MechanicsParameters{}.step_estimate, TimeStepEstimate::automatic);
    // A library caller that asks for the spectral step with the forward sweep is refused.
    EXPECT_THROW(estimate(pairwise, DashpotSweep::forward, TimeStepEstimate::spectral),
                 std::invalid_argument);
}

namespace {

// The 19 disks within 6 mm of particle 448 of the model-A UCS specimen (100 x 200 mm,
// seed 1) at its left edge, mid-height, where the forward sweep's vibration grew
// (docs/validation.md, "A numerical instability"): positions and radii in mm from the
// specimen's particles.csv; every pair closer than 1 um is one of its 33 bonds (the next
// gap is 26 um).
std::vector<Disk> model_a_free_edge() {
    const double mm = 1e-3;
    const double xyr[][3] = {
        {2.06972683, 97.14954840, 2.07082689}, {2.35613790, 92.73354680, 2.35712779},
        {4.05572285, 95.24766180, 0.67936753}, {5.96653128, 96.88105530, 1.83498705},
        {0.50273255, 95.10682410, 0.50370075}, {4.22961296, 88.89739260, 1.91374861},
        {6.12661737, 91.77454290, 1.53360198}, {5.33323451, 94.08868890, 0.91375163},
        {2.00546974, 89.88063630, 0.51834838}, {7.67119390, 98.90077980, 0.80902510},
        {6.70424015, 94.61113840, 0.55367802}, {9.35610418, 94.86393920, 2.11017691},
        {8.44869030, 97.56286020, 0.73929809}, {6.64718682, 89.67870180, 0.62700496},
        {8.11223059, 90.30123880, 0.93915746}, {8.48870289, 92.04235210, 0.84338291},
        {7.05384617, 93.60092850, 0.51596160}, {9.80869337, 98.06179360, 0.70969779},
        {10.68451470, 91.62560970, 1.39138760}};
    std::vector<Disk> disks;
    for (const auto& d : xyr)
        disks.push_back({{d[0] * mm, d[1] * mm}, d[2] * mm});
    return disks;
}

} // namespace

// Each pair's backward-Euler update is self-adjoint in the mass inner product, but a
// sweep of them in one order is not, and the springs' explicit step composed with it can
// grow below the springs' own limit. The symmetric sweep (the order over dt/2, then its
// reverse over dt/2) is self-adjoint, a contraction, positive definite: the step is then
// leapfrog with a symmetric implicit damping, stable up to the springs' limit whatever
// beta. On the edge cluster the forward sweep grows from 0.7 of that limit (the
// instability of the UCS test); the symmetric one holds up to it.
TEST(TimeStepPairwiseImplicit, SymmetricSweepIsStableUpToTheSpringsLimit) {
    const SingleThread serial;
    const auto cluster = [](double beta, DashpotSweep sweep) {
        return make_cluster(model_a_free_edge(), beta, 0.25e-3, DashpotScheme::pairwise_implicit,
                            TimeStepEstimate::row_sum, sweep, 1.0, 1e-6);
    };
    const Cluster undamped = cluster(0.0, DashpotSweep::symmetric);
    EXPECT_EQ(undamped.rest.bonds().size(), 33u);
    Simulation probe = undamped.rest;
    const double estimate = probe.stable_time_step();
    const double limit = critical_step(undamped, estimate);
    for (double beta : {1.0, 5.0}) {
        const Cluster symmetric = cluster(beta, DashpotSweep::symmetric);
        const Cluster forward = cluster(beta, DashpotSweep::forward);
        const double critical_forward = critical_step(forward, estimate);
        const Spectrum near_limit = spectrum(symmetric, 0.99 * limit);
        std::printf("[measured] free-edge cluster, beta = %.0f: springs' limit %.4e s (row-sum "
                    "estimate %.4e s); forward sweep critical %.4e s = %.3f of the limit; "
                    "symmetric sweep's spectral radius at 0.99 of the limit %.15f\n",
                    beta, limit, estimate, critical_forward, critical_forward / limit,
                    near_limit.radius);
        EXPECT_LE(near_limit.radius, 1.0 + stability_tolerance);
        EXPECT_LT(near_limit.invariance, 1e-9);
        EXPECT_LE(spectrum(symmetric, estimate).radius, 1.0 + stability_tolerance);
        EXPECT_LT(critical_forward, 0.95 * limit) << "the forward sweep should fail here";
    }
}
