// Unbonded contacts and walls (spec section 4), expected values derived by hand.

#include "../support/single_thread.hpp"
#include "core/constants.hpp"
#include "mechanics/bond_law.hpp"
#include "mechanics/contact_law.hpp"
#include "model/particles.hpp"
#include "simulation/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <omp.h>

using namespace hfdem;

namespace {

constexpr double density = 2620.0;
constexpr double thickness = 1.0;

using hfdem::test::SingleThread;

// Pair r_i = 1 mm, r_j = 3 mm with the default rock (E_p = 66 GPa, alpha = 0.55):
// L = 4 mm, D = 3 mm, k_n = E_p D t / L = 49.5e9 N/m, k_s = 27.225e9 N/m (E1-E4).
constexpr double ri = 1e-3, rj = 3e-3;
constexpr double kn = 49.5e9, ks = 27.225e9;

// Wall law: E* = [(1 - nu_p^2)/E_p + (1 - nu_w^2)/E_w]^-1 with nu_p = 0.25, E_p = 66e9,
// nu_w = 0.3, E_w = 200e9: 0.9375/66e9 + 0.91/200e9 = 1.4204545e-11 + 4.55e-12
// = 1.8754545e-11 1/Pa, E* = 5.332040e10 Pa, and k_n,wall = E* (2 r t) / r = 2 E* t
// = 1.066408e11 N/m whatever r; k_s,wall = 0.55 k_n,wall.
constexpr double kn_wall = 1.066408e11;

double disk_mass(double r) {
    return density * pi * r * r * thickness;
}

MechanicsParameters parameters(double beta, DashpotScheme scheme = DampingParameters{}.scheme) {
    MechanicsParameters p;
    p.damping.beta = beta;
    p.damping.scheme = scheme;
    return p;
}

} // namespace

TEST(ContactLaw, NormalForceIsKnTimesOverlapAndPushesApart) {
    // Overlap delta = 2e-6 m: F_n = k_n delta = 49.5e9 * 2e-6 = 99000 N, on j along +n.
    const Vec2 n{0.6, 0.8};
    const Vec2 xi{1e-3, 2e-3};
    const Vec2 xj = xi + (ri + rj - 2e-6) * n;
    SpringState springs{kn, ks, 0.0, 0.0, 0.0, 0.0};
    const PairForce f =
        evaluate_contact(springs, pair_kinematics(xi, xj, {}, {}, 0.0, 0.0), ri, rj, 0.5, 1e-9);
    EXPECT_NEAR(springs.normal_force, 99000.0, 1e-8 * 99000.0);
    EXPECT_NEAR(f.force_on_j.x, 99000.0 * 0.6, 1e-8 * 99000.0);
    EXPECT_NEAR(f.force_on_j.y, 99000.0 * 0.8, 1e-8 * 99000.0);
    EXPECT_EQ(f.moment_i, 0.0);
    EXPECT_EQ(f.moment_j, 0.0);
    EXPECT_EQ(springs.shear_force, 0.0);
}

TEST(ContactLaw, NoTensionAndNoForceApart) {
    // Spring k_n delta = 99000 N, dashpot C_n v_n with C_n = 1e5 N s/m.
    const Vec2 n{1.0, 0.0};
    const double delta = 2e-6, cn = 1e5;
    SpringState springs{kn, ks, cn, 0.0, 0.0, 0.0};
    const auto normal_force_at = [&](double vn, double overlap, double& shear) {
        springs.shear_force = shear;
        const PairKinematics k{n, ri + rj - overlap, vn, 0.0, 0.0, 0.0};
        const PairForce f = evaluate_contact(springs, k, ri, rj, 0.5, 1e-9);
        shear = springs.shear_force;
        return f;
    };
    double shear = 0.0;
    // Separating at v_n = k_n delta / (2 C_n) = 0.495 m/s: 99000 - 49500 = 49500 N.
    EXPECT_NEAR(normal_force_at(0.495, delta, shear).force_on_j.x, 49500.0, 1e-6);
    // Separating at v_n = 2 k_n delta / C_n = 1.98 m/s: 99000 - 198000 < 0 -> 0, never a pull.
    const PairForce pulled = normal_force_at(1.98, delta, shear);
    EXPECT_EQ(pulled.force_on_j.x, 0.0);
    EXPECT_EQ(pulled.force_on_j.y, 0.0);
    // Apart (negative overlap): nothing, and the shear history is cleared.
    shear = 123.0;
    const PairForce apart = normal_force_at(0.0, -1e-7, shear);
    EXPECT_EQ(apart.force_on_j, (Vec2{0.0, 0.0}));
    EXPECT_EQ(shear, 0.0);
}

TEST(ContactLaw, SeparatingOverlappingPairNeverPulls) {
    const SingleThread serial;
    // Two unbonded disks overlapping by 1e-6 m, flying apart at 0.2 m/s each, beta = 1
    // (C_n = 54162 N s/m). At first the spring wins (k_n delta = 49500 N > C_n v_n =
    // 21665 N) and the pair is pushed apart; once delta < C_n v_n / k_n (~4.4e-7 m) the
    // dashpot would pull, and the total normal force must be clamped at zero instead.
    // Once apart there is no force at all. The contact's force (spring and dashpot) is
    // checked in both the explicit law and the pairwise-implicit sweep, whose dashpot
    // force stops at minus the spring force.
    for (DashpotScheme scheme : {DashpotScheme::lagged, DashpotScheme::pairwise_implicit}) {
        SCOPED_TRACE(scheme == DashpotScheme::lagged ? "lagged" : "pairwise-implicit");
        Particles p;
        p.add({0.0, 0.0}, ri, density, thickness);
        p.add({ri + rj - 1e-6, 0.0}, rj, density, thickness);
        p.velocity[0] = {-0.2, 0.0};
        p.velocity[1] = {0.2, 0.0};
        Simulation sim(std::move(p), Walls{}, parameters(1.0, scheme));
        sim.set_time_step(2e-9);
        bool pushed = false, clamped = false;
        for (int step = 0; step < 2000; ++step) {
            const double d = sim.particles().position[1].x - sim.particles().position[0].x;
            sim.step();
            ASSERT_EQ(sim.contact_forces().size(), 1u);
            const Vec2 fj = sim.contact_forces()[0].force_on_j;
            ASSERT_GE(fj.x, 0.0) << "step " << step;
            pushed |= fj.x > 0.0;
            clamped |= (fj.x == 0.0 && d < ri + rj);
        }
        EXPECT_TRUE(pushed);
        EXPECT_TRUE(clamped);
        EXPECT_GT(sim.particles().position[1].x - sim.particles().position[0].x, ri + rj);
        EXPECT_EQ(sim.contact_forces()[0].force_on_j, (Vec2{0.0, 0.0}));
        EXPECT_EQ(sim.particles().force[1], (Vec2{0.0, 0.0}));
    }
}

TEST(ContactLaw, ShearUsesContactPointLevers) {
    // Cundall-Strack levers [choice]: overlap 2e-6 m, l_i = r_i - delta/2 = 0.999e-3 m,
    // l_j = r_j - delta/2 = 2.999e-3 m. Spins w_i = 10, w_j = -30 rad/s, no translation:
    // v_s = -(l_i w_i + l_j w_j) = -(9.99e-3 - 89.97e-3) = 0.07998 m/s;
    // F_s = k_s v_s dt = 27.225e9 * 0.07998 * 1e-9 = 2.1774555 N (no dashpot here);
    // moments l_i F_s and l_j F_s, force on j = F_n n - F_s s with F_n = 99000 N.
    const Vec2 n{0.6, 0.8}, s = perp(n);
    const Vec2 xi{0.0, 0.0}, xj = (ri + rj - 2e-6) * n;
    SpringState springs{kn, ks, 0.0, 0.0, 0.0, 0.0};
    const PairForce f =
        evaluate_contact(springs, pair_kinematics(xi, xj, {}, {}, 10.0, -30.0), ri, rj, 0.5, 1e-9);
    const double fs = 2.1774555;
    EXPECT_NEAR(springs.shear_force, fs, 1e-9);
    EXPECT_NEAR(f.moment_i, 0.999e-3 * fs, 1e-12); // 2.1752780e-3 N m
    EXPECT_NEAR(f.moment_j, 2.999e-3 * fs, 1e-12); // 6.5301890e-3 N m
    EXPECT_NEAR(dot(f.force_on_j, s), -fs, 1e-8);
    EXPECT_NEAR(dot(f.force_on_j, n), 99000.0, 1e-6);
    // No net moment about the origin: (x_j - x_i) x f_j + M_i + M_j = -d F_s + (l_i + l_j) F_s.
    EXPECT_NEAR(cross(xj - xi, f.force_on_j) + f.moment_i + f.moment_j, 0.0, 1e-12);
}

TEST(ContactLaw, CoulombSlidingAboveMuFnStickingBelow) {
    // Disk j (r = 3 mm, m_j = 2620 pi 9e-6 = 7.40787e-2 kg, rotation held: a sliding block)
    // pressed on a fixed disk i with overlap 1e-6 m: F_n = k_n 1e-6 = 49500 N, mu = 0.5,
    // limit mu F_n = 24750 N. A constant tangential push F along s is integrated by
    // leapfrog with the contact's tangential force -F_s, beta = 1 dashpots of the pair
    // (C_s = 2 sqrt(1.8 m_i k_n) sqrt(0.55) = 40168 N s/m).
    const double mj = disk_mass(rj);
    const PairSprings springs = pair_springs(ri, rj, disk_mass(ri), mj, RockMaterial{}, {1.0});
    const double limit = 0.5 * kn * 1e-6;
    const double dt = 1e-8;
    const auto push = [&](double applied, int steps, double& velocity, double& max_spring) {
        SpringState contact{springs.normal_stiffness, springs.shear_stiffness,
                            springs.normal_damping, springs.shear_damping};
        velocity = 0.0;
        max_spring = 0.0;
        double last_force = 0.0;
        for (int step = 0; step < steps; ++step) {
            const PairKinematics k{{1.0, 0.0}, ri + rj - 1e-6, 0.0, velocity, 0.0, 0.0};
            const PairForce f = evaluate_contact(contact, k, ri, rj, 0.5, dt);
            last_force = f.force_on_j.y; // s = (0, 1)
            max_spring = std::max(max_spring, std::abs(contact.shear_force));
            velocity += dt * (applied + last_force) / mj;
        }
        return last_force;
    };
    double v = 0.0, max_spring = 0.0;
    // Above the limit, F = 1.5 mu F_n = 37125 N: it slides, the spring sits at mu F_n and
    // there is no dashpot while sliding, so a = (37125 - 24750) / m_j = 1.67052e5 m/s^2.
    double v_half = 0.0;
    push(1.5 * limit, 5000, v_half, max_spring);
    const double force = push(1.5 * limit, 10000, v, max_spring);
    EXPECT_NEAR(force, -limit, 1e-9 * limit);
    EXPECT_NEAR(max_spring, limit, 1e-9 * limit);
    EXPECT_NEAR((v - v_half) / (5000 * dt), 0.5 * limit / mj, 1e-6 * limit / mj);
    EXPECT_NEAR(0.5 * limit / mj, 1.67052e5, 1.0);
    // Below, F = 0.4 mu F_n = 9900 N: it sticks; the spring stays under the limit (peak
    // at most 2 F = 0.8 mu F_n) and settles at F_s = F, u = F / k_s, v = 0.
    const double stuck_force = push(0.4 * limit, 10000, v, max_spring);
    EXPECT_LT(max_spring, limit);
    EXPECT_NEAR(stuck_force, -0.4 * limit, 1e-6 * limit);
    EXPECT_NEAR(v, 0.0, 1e-6);
}

TEST(ContactLaw, WallContactIsMirrorHalfBond) {
    // One disk r = 1 mm touching the bottom wall.
    Particles p;
    const double r = 1e-3;
    p.add({0.0, r}, r, density, thickness);
    Walls walls;
    walls[WallSide::bottom].active = true;
    walls[WallSide::bottom].position = 0.0;
    walls[WallSide::bottom].length = 2e-3;
    Simulation sim(std::move(p), walls, parameters(1.0));
    sim.stable_time_step(); // builds the contact lists
    ASSERT_EQ(sim.wall_contacts().size(), 1u);
    const WallContact& c = sim.wall_contacts()[0];
    EXPECT_NEAR(c.normal_stiffness, kn_wall, 1e-6 * kn_wall);
    EXPECT_NEAR(c.shear_stiffness, 0.55 * kn_wall, 1e-6 * kn_wall);
    // m_ij = 2 m: C_n = 2 sqrt(2 m k_n,wall).
    const double cn = 2.0 * std::sqrt(2.0 * disk_mass(r) * kn_wall);
    EXPECT_NEAR(c.normal_damping, cn, 1e-6 * cn);
    EXPECT_NEAR(c.shear_damping, cn * std::sqrt(0.55), 1e-6 * cn);
}

TEST(ContactLaw, WallLawForcesAndLevers) {
    // Bottom wall (normal (0, 1), s = z x n = (-1, 0)), overlap 1e-7 m:
    // F_n = k_n,wall 1e-7 = 10664.08 N upwards on the particle.
    const Vec2 normal{0.0, 1.0}, s = perp(normal);
    const double r = 1e-3, overlap = 1e-7, dt = 1e-9, ksw = 0.55 * kn_wall;
    SpringState springs{kn_wall, ksw, 0.0, 0.0, 0.0, 0.0};
    PairForce f = evaluate_wall_contact(springs, overlap, normal, {}, 0.0, r, 0.3, dt);
    EXPECT_NEAR(f.force_on_j.y, 10664.08, 1e-3);
    EXPECT_EQ(f.force_on_j.x, 0.0);
    // Spin w = 100 rad/s: the contact point sits at lever r - delta = 0.9999e-3 m below the
    // centre and slides at v_s = -lever w = -0.09999 m/s, F_s = k_s v_s dt
    // = 0.55 * 1.066408e11 * -0.09999e-9 = -5.86466 N; force on the particle -F_s s, moment
    // lever F_s (friction opposes the spin).
    springs.shear_force = 0.0;
    f = evaluate_wall_contact(springs, overlap, normal, {}, 100.0, r, 0.3, dt);
    const double fs = -ksw * 0.9999e-3 * 100.0 * dt;
    EXPECT_NEAR(fs, -5.86466, 1e-5);
    EXPECT_NEAR(springs.shear_force, fs, 1e-12);
    EXPECT_NEAR(dot(f.force_on_j, s), -fs, 1e-12);
    EXPECT_NEAR(f.moment_j, 0.9999e-3 * fs, 1e-14);
    EXPECT_LT(f.moment_j * 100.0, 0.0);
    // Friction limit mu_w F_n = 0.3 * 10664.08 = 3199.224 N: a large slide clamps there.
    springs.shear_force = 0.0;
    f = evaluate_wall_contact(springs, overlap, normal, {5e3, 0.0}, 0.0, r, 0.3, dt);
    EXPECT_NEAR(std::abs(springs.shear_force), 3199.224, 1e-3);
    EXPECT_NEAR(std::abs(f.force_on_j.x), 3199.224, 1e-3);
    // Frictionless wall (mu_w = 0, the reference cases): no tangential force at all.
    springs.shear_force = 0.0;
    f = evaluate_wall_contact(springs, overlap, normal, {1.0, 0.0}, 50.0, r, 0.0, dt);
    EXPECT_EQ(f.force_on_j.x, 0.0);
    EXPECT_EQ(f.moment_j, 0.0);
    // No tension: moving away from the wall fast (dashpot 1e5 N s/m at 1 m/s against
    // 10664 N of spring) gives zero, not a pull.
    springs.shear_force = 0.0;
    springs.normal_damping = 1e5;
    f = evaluate_wall_contact(springs, overlap, normal, {0.0, 1.0}, 0.0, r, 0.3, dt);
    EXPECT_EQ(f.force_on_j.y, 0.0);
}

TEST(ContactLaw, ParticlePressedOnWallRestsAtOverlapFOverK) {
    const SingleThread serial;
    // The engine has no gravity: a constant force comes from a servo wall. One disk
    // r = 1 mm between a fixed left wall and a servo right wall holding 10 MPa over a
    // length of 2 mm (top/bottom inactive): F = sigma L t = 10e6 * 2e-3 = 2e4 N. At rest
    // both walls press with F, so each overlap is F / k_n,wall = 2e4 / 1.066408e11
    // = 1.875454e-7 m.
    const double r = 1e-3;
    Particles p;
    p.add({0.0, 0.0}, r, density, thickness);
    Walls walls;
    walls[WallSide::left].active = true;
    walls[WallSide::left].position = -r;
    walls[WallSide::left].length = 2e-3;
    walls[WallSide::right].active = true;
    walls[WallSide::right].position = r;
    walls[WallSide::right].control = WallControl::servo;
    walls[WallSide::right].target_stress = 10e6;
    walls[WallSide::right].length = 2e-3;
    MechanicsParameters params = parameters(1.0);
    params.servo.max_step = 1e-9; // at most 1e-6 r per step
    Simulation sim(std::move(p), walls, params);
    sim.set_time_step(0.5 * sim.stable_time_step());
    sim.run(3000);
    const double overlap_expected = 1.875454e-7;
    const double left_overlap =
        r - (sim.particles().position[0].x - sim.walls()[WallSide::left].position);
    const double right_overlap =
        r - (sim.walls()[WallSide::right].position - sim.particles().position[0].x);
    std::printf("[measured] disk on wall: overlap %.7e m (F/k = %.7e), right wall stress %.6e Pa\n",
                left_overlap, overlap_expected, sim.wall_stress(WallSide::right));
    EXPECT_NEAR(left_overlap, overlap_expected, 1e-4 * overlap_expected);
    EXPECT_NEAR(right_overlap, overlap_expected, 1e-4 * overlap_expected);
    EXPECT_NEAR(sim.wall_stress(WallSide::right), 10e6, 1e-4 * 10e6);
    EXPECT_NEAR(sim.wall_stress(WallSide::left), 10e6, 1e-4 * 10e6);
    EXPECT_NEAR(sim.particles().velocity[0].x, 0.0, 1e-6);
}
