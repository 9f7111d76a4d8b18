// The bond law of spec section 2 (E1-E8, E13) on one or two bonds, expected values
// derived by hand in the comments.

#include "../support/single_thread.hpp"
#include "core/constants.hpp"
#include "core/random.hpp"
#include "mechanics/bond_law.hpp"
#include "model/particles.hpp"
#include "simulation/simulation.hpp"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <omp.h>
#include <vector>

using namespace hfdem;

namespace {

constexpr double young = 66e9; // E_p, Pa
constexpr double alpha = 0.55; // k_s / k_n
constexpr double density = 2620.0;
constexpr double thickness = 1.0;

using hfdem::test::SingleThread;

MechanicsParameters parameters(double beta, DashpotScheme scheme = DampingParameters{}.scheme) {
    MechanicsParameters p;
    p.damping.scheme = scheme;
    p.rock.young_modulus = young;
    p.rock.stiffness_ratio = alpha;
    p.rock.density = density;
    p.rock.thickness = thickness;
    p.rock.tensile_strength = 1e30; // nothing breaks in these tests
    p.rock.shear_strength = 1e30;
    p.damping.beta = beta;
    return p;
}

double disk_mass(double r) {
    return density * pi * r * r * thickness;
}

// Disk i of radius ri at `origin`, disk j of radius rj touching it along the unit
// vector n; the pair is bonded.
Simulation bonded_pair(double ri, double rj, Vec2 n, double beta, Vec2 origin = {0.0, 0.0},
                       DashpotScheme scheme = DampingParameters{}.scheme) {
    Particles p;
    p.add(origin, ri, density, thickness);
    p.add(origin + (ri + rj) * n, rj, density, thickness);
    Simulation sim(std::move(p), Walls{}, parameters(beta, scheme));
    sim.bond_touching_pairs(1e-9);
    return sim;
}

// The pair used throughout: r_i = 1 mm, r_j = 3 mm.
//   L = r_i + r_j = 4 mm                                   (E1)
//   D = 4 r_i r_j / (r_i + r_j) = 12 / 4 = 3 mm             (E2)
//   A = D t = 3e-3 m^2, I = t D^3 / 12 = 27e-9 / 12 = 2.25e-9 m^4   (E3)
//   k_n = E_p A / L = 66e9 * 3e-3 / 4e-3 = 49.5e9 N/m       (E4)
//   k_s = 0.55 k_n = 27.225e9 N/m
//   k_theta = E_p I / L = 66e9 * 2.25e-9 / 4e-3 = 37125 N m/rad
constexpr double ri = 1e-3, rj = 3e-3, pair_length = 4e-3, pair_width = 3e-3;
constexpr double kn = 49.5e9, ks = 27.225e9, ktheta = 37125.0;

const Vec2 n30{std::sqrt(3.0) / 2.0, 0.5}; // centre line at 30 degrees

void expect_vec_near(Vec2 actual, Vec2 expected, double tol) {
    EXPECT_NEAR(actual.x, expected.x, tol);
    EXPECT_NEAR(actual.y, expected.y, tol);
}

} // namespace

TEST(BondLaw, SpringsFromBeamTheoryE1ToE4AndDashpotsE13) {
    const double mi = disk_mass(ri), mj = disk_mass(rj); // m_j = 9 m_i
    const double beta = 0.3;
    const PairSprings s = pair_springs(ri, rj, mi, mj, parameters(beta).rock, {beta});
    EXPECT_NEAR(s.length, pair_length, 1e-18);
    EXPECT_NEAR(s.width, pair_width, 1e-18);
    EXPECT_NEAR(s.normal_stiffness, kn, 1e-14 * kn);
    EXPECT_NEAR(s.shear_stiffness, ks, 1e-14 * ks);
    EXPECT_NEAR(s.rotational_stiffness, ktheta, 1e-14 * ktheta);
    // m_ij = 2 m_i m_j / (m_i + m_j) = 2 * 9 / 10 m_i = 1.8 m_i, with
    // m_i = 2620 pi 1e-6 = 8.23097e-3 kg: C_n = beta 2 sqrt(1.8 m_i k_n) = 0.3 * 54162.
    const double cn = beta * 2.0 * std::sqrt(1.8 * mi * kn);
    EXPECT_NEAR(cn, 0.3 * 54162.0, 0.3 * 1.0); // the hand figure, to 5 digits
    EXPECT_NEAR(s.normal_damping, cn, 1e-14 * cn);
    EXPECT_NEAR(s.shear_damping, cn * std::sqrt(alpha), 1e-14 * cn); // C_s = C_n sqrt(k_s/k_n)

    // Equal radii: D = L = 2r, so k_n = E_p t whatever r, and k_theta = E_p t (2r)^2 / 12.
    const PairSprings e = pair_springs(2.5e-3, 2.5e-3, 1.0, 1.0, parameters(0.0).rock, {0.0});
    EXPECT_NEAR(e.normal_stiffness, 66e9, 1e-14 * 66e9);
    EXPECT_NEAR(e.rotational_stiffness, 66e9 * 25e-6 / 12.0, 1e-9);
    EXPECT_EQ(e.normal_damping, 0.0);
}

TEST(BondLaw, BondingFindsTheTouchingPairWithItsSprings) {
    Simulation sim = bonded_pair(ri, rj, n30, 0.0);
    ASSERT_EQ(sim.bonds().size(), 1u);
    const Bond& b = sim.bonds()[0];
    EXPECT_EQ(b.i, 0);
    EXPECT_EQ(b.j, 1);
    EXPECT_TRUE(b.intact);
    EXPECT_NEAR(b.rest_distance, pair_length, 1e-18);
    EXPECT_NEAR(b.normal_stiffness, kn, 1e-12 * kn);
    EXPECT_NEAR(b.width, pair_width, 1e-18);
}

TEST(BondLaw, NormalSpringForceIsKnTimesChangeOfLength) {
    for (double delta : {1e-7, -1e-7}) { // stretch, then compression
        Simulation sim = bonded_pair(ri, rj, n30, 0.0);
        sim.particles().position[1] = (pair_length + delta) * n30;
        sim.set_time_step(1e-9);
        sim.step();
        // F_n = k_n (L0 - d) = -k_n delta; force on j = F_n n, on i = -F_n n.
        // Stretch 1e-7 m: F_n = -4950 N (tension pulls j back towards i).
        const double fn = -kn * delta;
        EXPECT_NEAR(sim.bonds()[0].normal_force, fn, 1e-9 * std::abs(fn));
        expect_vec_near(sim.particles().force[1], fn * n30, 1e-9 * std::abs(fn));
        expect_vec_near(sim.particles().force[0], -fn * n30, 1e-9 * std::abs(fn));
        EXPECT_EQ(sim.bonds()[0].shear_force, 0.0);
        EXPECT_EQ(sim.particles().moment[0], 0.0);
        EXPECT_EQ(sim.particles().moment[1], 0.0);
    }
}

TEST(BondLaw, ShearSpringForceIsKsTimesShearDisplacement) {
    // j moves u = 1e-7 m along s = z x n in one step (lagged velocity u / dt):
    // F_s = k_s u = 27.225e9 * 1e-7 = 2722.5 N. Force on j: -F_s s; on i: +F_s s.
    // Both moments (d/2) F_s = 2e-3 * 2722.5 = 5.445 N m (d = L at the evaluation).
    const Vec2 s = perp(n30);
    const double dt = 1e-9, u = 1e-7;
    Simulation sim = bonded_pair(ri, rj, n30, 0.0);
    sim.particles().velocity[1] = (u / dt) * s;
    sim.set_time_step(dt);
    sim.step();
    const double fs = 2722.5;
    EXPECT_NEAR(sim.bonds()[0].shear_force, fs, 1e-9 * fs);
    EXPECT_NEAR(sim.bonds()[0].normal_force, 0.0, 1e-12);
    expect_vec_near(sim.particles().force[1], -fs * s, 1e-9 * fs);
    expect_vec_near(sim.particles().force[0], fs * s, 1e-9 * fs);
    EXPECT_NEAR(sim.particles().moment[0], 5.445, 1e-9 * 5.445);
    EXPECT_NEAR(sim.particles().moment[1], 5.445, 1e-9 * 5.445);
    EXPECT_EQ(sim.bonds()[0].moment, 0.0);
}

TEST(BondLaw, ShearSpringSeesBothSpinsThroughTheHalfDistanceLever) {
    // Both spins w = 25 rad/s, no translation: v_s = -(d/2)(w_i + w_j) = -L w = -0.1 m/s,
    // F_s = k_s v_s dt = -27.225e9 * 0.1 * 1e-9 = -2.7225 N; moments (d/2) F_s = -5.445e-3.
    // The relative spin is zero, so no rotational moment.
    const double dt = 1e-9, w = 25.0;
    Simulation sim = bonded_pair(ri, rj, n30, 0.0);
    sim.particles().spin[0] = w;
    sim.particles().spin[1] = w;
    sim.set_time_step(dt);
    sim.step();
    EXPECT_NEAR(sim.bonds()[0].shear_force, -2.7225, 1e-9);
    EXPECT_EQ(sim.bonds()[0].moment, 0.0);
    expect_vec_near(sim.particles().force[1], 2.7225 * perp(n30), 1e-9);
    EXPECT_NEAR(sim.particles().moment[0], -5.445e-3, 1e-12);
    EXPECT_NEAR(sim.particles().moment[1], -5.445e-3, 1e-12);
}

TEST(BondLaw, RotationalSpringResistsRelativeRotationE7) {
    const double dt = 1e-9, w = 25.0;
    {
        // w_i = -w, w_j = +w: v_s = -(d/2)(w_i + w_j) = 0, no shear.
        // M = k_theta (w_j - w_i) dt = 37125 * 50 * 1e-9 = 1.85625e-3 N m;
        // +M on i, -M on j (the spring resists the relative rotation).
        Simulation sim = bonded_pair(ri, rj, n30, 0.0);
        sim.particles().spin[0] = -w;
        sim.particles().spin[1] = w;
        sim.set_time_step(dt);
        sim.step();
        EXPECT_NEAR(sim.bonds()[0].moment, 1.85625e-3, 1e-15);
        EXPECT_EQ(sim.bonds()[0].shear_force, 0.0);
        EXPECT_NEAR(sim.particles().moment[0], 1.85625e-3, 1e-15);
        EXPECT_NEAR(sim.particles().moment[1], -1.85625e-3, 1e-15);
        EXPECT_EQ(sim.particles().force[1], (Vec2{0.0, 0.0}));
    }
    {
        // j alone spins w: M = k_theta w dt = 9.28125e-4 N m and
        // F_s = -k_s (d/2) w dt = -27.225e9 * 2e-3 * 25e-9 = -1.36125 N, so
        // moment_i = (d/2) F_s + M = -2.7225e-3 + 9.28125e-4 = -1.794375e-3,
        // moment_j = (d/2) F_s - M = -2.7225e-3 - 9.28125e-4 = -3.650625e-3.
        Simulation sim = bonded_pair(ri, rj, n30, 0.0);
        sim.particles().spin[1] = w;
        sim.set_time_step(dt);
        sim.step();
        EXPECT_NEAR(sim.bonds()[0].moment, 9.28125e-4, 1e-15);
        EXPECT_NEAR(sim.bonds()[0].shear_force, -1.36125, 1e-10);
        EXPECT_NEAR(sim.particles().moment[0], -1.794375e-3, 1e-13);
        EXPECT_NEAR(sim.particles().moment[1], -3.650625e-3, 1e-13);
    }
}

TEST(BondLaw, SpringPowerEqualsMinusRateOfSpringEnergy) {
    // For any state, the power of the bond's spring forces and moments on the two
    // particles, P = f_i.v_i + f_j.v_j + M_i w_i + M_j w_j, must equal -dE/dt with
    // E = F_n^2/2k_n + F_s^2/2k_s + M^2/2k_theta and the spring rates the law itself
    // produces (dF_n/dt by central difference of the positions, dF_s/dt and dM/dt from
    // one increment over h). No damping.
    Random rng(7);
    const PairSprings springs =
        pair_springs(ri, rj, disk_mass(ri), disk_mass(rj), parameters(0.0).rock, {0.0});
    for (int trial = 0; trial < 20; ++trial) {
        const double angle = rng.uniform(0.0, 2.0 * pi);
        const Vec2 n{std::cos(angle), std::sin(angle)};
        const Vec2 xi{rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3)};
        const Vec2 xj = xi + pair_length * (1.0 + rng.uniform(-1e-4, 1e-4)) * n;
        Bond bond = make_bond(0, 1, pair_length, springs);
        bond.shear_force = rng.uniform(-1e5, 1e5);
        bond.moment = rng.uniform(-50.0, 50.0);
        const Vec2 vi{rng.uniform(-1, 1), rng.uniform(-1, 1)};
        const Vec2 vj{rng.uniform(-1, 1), rng.uniform(-1, 1)};
        const double wi = rng.uniform(-500, 500), wj = rng.uniform(-500, 500);

        Bond now = bond;
        const PairForce f = evaluate_bond(now, pair_kinematics(xi, xj, vi, vj, wi, wj), 0.0);
        const double power =
            dot(-f.force_on_j, vi) + dot(f.force_on_j, vj) + f.moment_i * wi + f.moment_j * wj;

        const double h = 1e-10;
        Bond plus = bond, minus = bond;
        evaluate_bond(plus, pair_kinematics(xi + h * vi, xj + h * vj, vi, vj, wi, wj), h);
        evaluate_bond(minus, pair_kinematics(xi - h * vi, xj - h * vj, vi, vj, wi, wj), 0.0);
        const double dfn = (plus.normal_force - minus.normal_force) / (2.0 * h);
        const double dfs = (plus.shear_force - bond.shear_force) / h;
        const double dm = (plus.moment - bond.moment) / h;
        const double energy_rate = now.normal_force * dfn / bond.normal_stiffness +
                                   now.shear_force * dfs / bond.shear_stiffness +
                                   now.moment * dm / bond.rotational_stiffness;
        const double scale = std::abs(now.normal_force * dfn / bond.normal_stiffness) +
                             std::abs(now.shear_force * dfs / bond.shear_stiffness) +
                             std::abs(now.moment * dm / bond.rotational_stiffness);
        EXPECT_NEAR(power, -energy_rate, 1e-6 * scale) << "trial " << trial;
    }
}

TEST(BondLaw, NormalModeFrequencyIsSqrtKnOverReducedMass) {
    const SingleThread serial;
    // Undamped pair r_i = 1 mm, r_j = 3 mm stretched along x and released: the gap
    // xi = d - L0 obeys m_red xi'' = -k_n xi with m_red = m_i m_j / (m_i + m_j) = 0.9 m_i
    // = 7.40787e-3 kg, so omega = sqrt(49.5e9 / 7.40787e-3) = 2.58497e6 rad/s.
    // Leapfrog's own frequency is (2/dt) asin(omega dt / 2), (omega dt)^2/24 above.
    const double mi = disk_mass(ri);
    const double m_red = 0.9 * mi;
    const double omega = std::sqrt(kn / m_red);
    EXPECT_NEAR(omega, 2.58497e6, 5.0);
    const double period = 2.0 * pi / omega;
    const double dt = period / 100.0;
    Simulation sim = bonded_pair(ri, rj, {1.0, 0.0}, 0.0);
    sim.particles().position[1].x += 1e-7;
    sim.set_time_step(dt);

    std::vector<double> crossings;
    double previous = 1e-7;
    for (int k = 1; k <= 1000; ++k) { // 10 periods
        sim.step();                   // positions now at time k dt
        const double gap = sim.particles().position[1].x - sim.particles().position[0].x - 4e-3;
        if ((previous > 0.0) != (gap > 0.0))
            crossings.push_back(dt * ((k - 1) + previous / (previous - gap)));
        previous = gap;
    }
    ASSERT_GE(crossings.size(), 19u);
    const double half_periods = static_cast<double>(crossings.size() - 1);
    const double measured = pi * half_periods / (crossings.back() - crossings.front());
    const double leapfrog = 2.0 / dt * std::asin(omega * dt / 2.0);
    std::printf("[measured] bonded pair normal mode: omega = %.6e rad/s, analytic %.6e "
                "(rel. error %.2e), leapfrog dispersion %.6e (rel. error %.2e)\n",
                measured, omega, measured / omega - 1.0, leapfrog, measured / leapfrog - 1.0);
    EXPECT_NEAR(measured / omega, 1.0, 5e-4);
    EXPECT_NEAR(measured / leapfrog, 1.0, 1e-5);
    // A pure normal mode: no shear, no moment.
    EXPECT_NEAR(sim.bonds()[0].shear_force, 0.0, 1e-9);
    EXPECT_NEAR(sim.particles().position[1].y, 0.0, 1e-18);
}

TEST(BondLaw, DampingRatioFromLogarithmicDecrement) {
    const SingleThread serial;
    // Equal pair r = 1 mm: m_ij = 2 m m / 2m = m, C_n = beta 2 sqrt(m k_n), and the gap
    // obeys m_red xi'' + C_n xi' + k_n xi = 0 with m_red = m/2, so
    //   zeta = C_n / (2 sqrt(k_n m_red)) = 2 beta sqrt(m k_n) / (2 sqrt(k_n m / 2))
    //        = beta sqrt(2) = 0.0707107 for beta = 0.05.
    // Measured from the log decrement delta over successive maxima:
    //   zeta = delta / sqrt(4 pi^2 + delta^2).
    const double beta = 0.05, r = 1e-3;
    const double m = disk_mass(r), k = 66e9; // equal radii: k_n = E_p t
    const double zeta = beta * std::sqrt(2.0);
    const double omega = std::sqrt(k / (0.5 * m));
    const double dt = 2.0 * pi / omega / 200.0;
    for (DashpotScheme kind : {DashpotScheme::lagged, DashpotScheme::pairwise_implicit}) {
        const bool lagged = kind == DashpotScheme::lagged;
        SCOPED_TRACE(lagged ? "lagged" : "pairwise-implicit");
        Simulation sim = bonded_pair(r, r, {1.0, 0.0}, beta, {0.0, 0.0}, kind);
        EXPECT_NEAR(sim.bonds()[0].normal_damping, beta * 2.0 * std::sqrt(m * k), 1e-9);
        sim.particles().position[1].x += 1e-7;
        sim.set_time_step(dt);

        std::vector<double> gaps;
        for (int step = 0; step < 1700; ++step) { // 8.5 periods
            sim.step();
            gaps.push_back(sim.particles().position[1].x - sim.particles().position[0].x - 2e-3);
        }
        // Maxima refined by a parabola through the three samples around each.
        std::vector<double> peaks;
        for (std::size_t q = 1; q + 1 < gaps.size(); ++q) {
            const double a = gaps[q - 1], b = gaps[q], c = gaps[q + 1];
            if (b > a && b >= c && b > 0.0) {
                const double p = 0.5 * (a - c) / (a - 2.0 * b + c);
                peaks.push_back(b - 0.25 * (a - c) * p);
            }
        }
        ASSERT_GE(peaks.size(), 7u);
        const double cycles = static_cast<double>(peaks.size() - 1);
        const double decrement = std::log(peaks.front() / peaks.back()) / cycles;
        const double measured = decrement / std::sqrt(4.0 * pi * pi + decrement * decrement);

        // What each scheme gives exactly, from the eigenvalues lambda of its one-step map
        // on (xi, xi'): delta = 2 pi (-ln |lambda|) / arg lambda.
        //   lagged (dashpot on the lagged velocity): lambda^2 - (2 - h^2 w^2 - h g) lambda
        //     + (1 - h g) = 0, |lambda|^2 = 1 - h g;
        //   pairwise-implicit (kick v* = v - h w^2 xi, v+ = v* / (1 + h g), xi+ = xi + h v+):
        //     |lambda|^2 = det = 1 / (1 + h g), trace = 1 + (1 - h^2 w^2) / (1 + h g).
        const double h = dt, w2 = k / (0.5 * m), g = sim.bonds()[0].normal_damping / (0.5 * m);
        const double det = lagged ? 1.0 - h * g : 1.0 / (1.0 + h * g);
        const double trace =
            lagged ? 2.0 - h * h * w2 - h * g : 1.0 + (1.0 - h * h * w2) / (1.0 + h * g);
        const double theta = std::acos(trace / (2.0 * std::sqrt(det)));
        const double scheme_decrement = 2.0 * pi * (-0.5 * std::log(det)) / theta;
        const double scheme =
            scheme_decrement / std::sqrt(4.0 * pi * pi + scheme_decrement * scheme_decrement);
        std::printf("[measured] damping ratio beta = 0.05, %s: zeta = %.6f, analytic beta sqrt 2 "
                    "= %.6f (rel. error %.2e), the scheme's prediction %.6f (rel. error %.2e)\n",
                    lagged ? "lagged" : "pairwise-implicit", measured, zeta, measured / zeta - 1.0,
                    scheme, measured / scheme - 1.0);
        EXPECT_NEAR(measured / zeta, 1.0, 1e-2);
        EXPECT_NEAR(measured / scheme, 1.0, 1e-4);
    }
}

TEST(BondLaw, RigidTranslationCreatesNoForce) {
    const SingleThread serial;
    // Both particles at the same velocity: v_n = 0, v_s = 0, no relative spin, so no
    // spring or dashpot force, over many steps (beta = 1 to include the dashpots).
    // Reference: a relative velocity as large would give k_s |v| dt ~ 1e3 N in one step.
    Simulation sim = bonded_pair(ri, rj, n30, 1.0);
    const Vec2 v{3.0, -2.0};
    sim.particles().velocity = {v, v};
    const double dt = 1e-8;
    sim.set_time_step(dt);
    const double reference = ks * norm(v) * dt;
    for (int step = 0; step < 200; ++step) {
        sim.step();
        const Bond& b = sim.bonds()[0];
        ASSERT_LE(std::abs(b.normal_force), 1e-9 * reference) << step;
        ASSERT_LE(std::abs(b.shear_force), 1e-9 * reference) << step;
        ASSERT_LE(std::abs(b.moment), 1e-9 * reference * ri) << step;
        ASSERT_LE(norm(sim.particles().force[1]), 1e-9 * reference) << step;
    }
    expect_vec_near(sim.particles().velocity[1], v, 1e-12);
}

TEST(BondLaw, RigidRotationAboutMidpointCreatesNoForce) {
    const SingleThread serial;
    // Pair rotating at Omega about its midpoint c: v_p = Omega z x (x_p - c), both spins
    // Omega. Then (v_j - v_i).n = 0, (v_j - v_i).s = Omega d = (d/2)(w_i + w_j), so
    // v_s = 0, and w_j - w_i = 0: no force in the first step to round-off. Later steps
    // see only the centrifugal stretch, second order in Omega dt: until the spring takes
    // up the centripetal force the particles fly straight, and after n steps the pair is
    // longer by d ((1 + (n Omega dt)^2)^(1/2) - 1) ~ d (n Omega dt)^2 / 2.
    const double omega = 50.0, dt = 1e-8;
    Simulation sim = bonded_pair(ri, rj, n30, 1.0, {1e-3, -2e-3});
    auto& P = sim.particles();
    const Vec2 c = 0.5 * (P.position[0] + P.position[1]);
    for (std::size_t k = 0; k < 2; ++k) {
        P.velocity[k] = omega * perp(P.position[k] - c);
        P.spin[k] = omega;
    }
    sim.set_time_step(dt);
    // Without the spins the shear spring would take k_s Omega d dt = 54.45 N per step.
    const double reference = ks * omega * pair_length * dt;
    // Twice that stretch, as a force bound: k_n d (n Omega dt)^2.
    const double centrifugal_scale = kn * pair_length * (omega * dt) * (omega * dt);
    for (int step = 1; step <= 10; ++step) {
        sim.step();
        const Bond& b = sim.bonds()[0];
        const double tol = step == 1 ? 1e-9 * reference : 1e-6 * reference;
        ASSERT_LE(std::abs(b.shear_force), tol) << step;
        ASSERT_LE(std::abs(b.moment), tol * ri) << step;
        ASSERT_LE(std::abs(b.normal_force), tol + step * step * centrifugal_scale) << step;
        ASSERT_LE(std::abs(P.moment[0]), tol * ri) << step;
    }
}

TEST(BondLaw, RigidRotationOfLoadedPairCreatesNoShear) {
    // The d/2 lever of E6 [choice]: a stretched pair (d = L0 + 5e-7 m) turning rigidly has
    // (v_j - v_i).s = Omega d and (d/2)(2 Omega) = Omega d: v_s = 0 exactly. With the
    // source's L/2 it would be Omega (d - L0), F_s = k_s Omega 5e-7 dt = 6.8e-3 N per step.
    const double omega = 50.0, dt = 1e-8, stretch = 5e-7;
    Simulation sim = bonded_pair(ri, rj, n30, 1.0);
    auto& P = sim.particles();
    P.position[1] = (pair_length + stretch) * n30;
    const Vec2 c = 0.5 * (P.position[0] + P.position[1]);
    for (std::size_t k = 0; k < 2; ++k) {
        P.velocity[k] = omega * perp(P.position[k] - c);
        P.spin[k] = omega;
    }
    sim.set_time_step(dt);
    sim.step();
    const double wrong_lever_force = ks * omega * stretch * dt;
    EXPECT_NEAR(sim.bonds()[0].shear_force, 0.0, 1e-9 * wrong_lever_force);
    // The force on j is the tension alone, F_n n = -k_n 5e-7 n = -24750 n.
    const Vec2 f = sim.particles().force[1];
    EXPECT_NEAR(dot(f, perp(n30)), 0.0, 1e-9 * wrong_lever_force);
    EXPECT_NEAR(dot(f, n30), -kn * stretch, 1e-8 * kn * stretch);
}

TEST(BondLaw, EnergyConservedInUndampedThreeParticleCluster) {
    const SingleThread serial;
    // Three mutually tangent disks r = 1, 2, 1.5 mm (three bonds), small random
    // velocities and spins, no damping. Leapfrog conserves exactly, for a linear system,
    // E_n = (1/2) v(n-1/2) M v(n+1/2) + U(x_n), U = sum F_n^2/2k_n + F_s^2/2k_s +
    // M^2/2k_theta; the geometric nonlinearity is of the order of the strains (~1e-7).
    // Placing disk 3: a = r1 + r3, b = r2 + r3, c = r1 + r2; x = (a^2 - b^2 + c^2)/(2c),
    // y = sqrt(a^2 - x^2).
    const double r1 = 1e-3, r2 = 2e-3, r3 = 1.5e-3;
    const double a = r1 + r3, b = r2 + r3, c = r1 + r2;
    const double x3 = (a * a - b * b + c * c) / (2.0 * c);
    Particles p;
    p.add({0.0, 0.0}, r1, density, thickness);
    p.add({c, 0.0}, r2, density, thickness);
    p.add({x3, std::sqrt(a * a - x3 * x3)}, r3, density, thickness);
    Random rng(3);
    for (std::size_t k = 0; k < 3; ++k) {
        p.velocity[k] = {rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3)};
        p.spin[k] = rng.uniform(-1e-3, 1e-3) / p.radius[k];
    }
    Simulation sim(std::move(p), Walls{}, parameters(0.0));
    sim.bond_touching_pairs(1e-9);
    ASSERT_EQ(sim.bonds().size(), 3u);
    sim.set_time_step(0.5 * sim.stable_time_step());

    double e0 = 0.0, worst = 0.0;
    for (int step = 0; step < 3000; ++step) {
        const std::vector<Vec2> v_before = sim.particles().velocity;
        const std::vector<double> w_before = sim.particles().spin;
        sim.step();
        const auto& P = sim.particles();
        double energy = 0.0;
        for (std::size_t k = 0; k < 3; ++k)
            energy += 0.5 * P.mass[k] * dot(v_before[k], P.velocity[k]) +
                      0.5 * P.inertia[k] * w_before[k] * P.spin[k];
        for (const Bond& bd : sim.bonds())
            energy += bd.normal_force * bd.normal_force / (2.0 * bd.normal_stiffness) +
                      bd.shear_force * bd.shear_force / (2.0 * bd.shear_stiffness) +
                      bd.moment * bd.moment / (2.0 * bd.rotational_stiffness);
        if (step == 0)
            e0 = energy;
        worst = std::max(worst, std::abs(energy - e0));
    }
    std::printf("[measured] 3-disk cluster, beta = 0, dt = 0.5 dt_auto, 3000 steps: "
                "max |E - E0| / E0 = %.2e\n",
                worst / e0);
    EXPECT_LE(worst, 1e-6 * e0);
}
