// Conservation laws, determinism and confinement of the mechanics engine on small
// hand-made specimens (seconds in all).

#include "mechanics/neighbour_grid.hpp"
#include "mechanics_clusters.hpp"
#include "simulation/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <omp.h>
#include <vector>

using namespace hfdem;
using namespace hfdem::test;

namespace {

constexpr double density = 2620.0;
constexpr double thickness = 1.0;

MechanicsParameters parameters(double beta, bool unbreakable,
                               DashpotScheme scheme = DashpotScheme::semi_implicit) {
    MechanicsParameters p;
    p.damping.beta = beta;
    p.damping.scheme = scheme;
    if (unbreakable) {
        p.rock.tensile_strength = 1e30;
        p.rock.shear_strength = 1e30;
    }
    return p;
}

// A bonded cluster of `count` disks with model A radii (0.5-2.5 mm), no walls.
Simulation model_a_cluster(std::size_t count, double beta, std::uint64_t seed,
                           DashpotScheme scheme = DashpotScheme::semi_implicit) {
    const auto disks = tangent_cluster(uniform_radii(count, 0.5e-3, 2.5e-3, seed), 0.05e-3);
    Simulation sim(make_particles(disks, density, thickness), Walls{},
                   parameters(beta, true, scheme));
    sim.bond_touching_pairs(1e-9);
    return sim;
}

Vec2 linear_momentum(const Particles& p) {
    Vec2 total{};
    for (std::size_t k = 0; k < p.size(); ++k)
        total += p.mass[k] * p.velocity[k];
    return total;
}

// sum m x x v + J omega about the origin. With the state after a step (x(n+1),
// v(n+1/2)) leapfrog conserves it exactly when the internal forces have no net moment.
double angular_momentum(const Particles& p) {
    double total = 0.0;
    for (std::size_t k = 0; k < p.size(); ++k)
        total += p.mass[k] * cross(p.position[k], p.velocity[k]) + p.inertia[k] * p.spin[k];
    return total;
}

// The same with the inertia the spins are integrated with (J + dt D, semi-implicit
// dashpots): the angular momentum that scheme conserves exactly.
double integrated_angular_momentum(const Simulation& sim) {
    const Particles& p = sim.particles();
    double total = 0.0;
    for (std::size_t k = 0; k < p.size(); ++k)
        total +=
            p.mass[k] * cross(p.position[k], p.velocity[k]) + sim.integrated_inertia(k) * p.spin[k];
    return total;
}

// Total energy in the form leapfrog conserves for a linear undamped system (see
// mechanics_clusters.hpp): steps once and returns E_n.
double step_and_energy(Simulation& sim) {
    const Particles before = sim.particles();
    sim.step();
    return leapfrog_kinetic_energy(before, sim.particles()) + bond_spring_energy(sim.bonds());
}

} // namespace

TEST(MechanicsValidation, IsolatedClusterConservesMomentum) {
    const SingleThread serial;
    // 40 bonded disks, random velocities and spins (0.05 m/s), dashpots on (beta = 1):
    // every interaction is internal (equal and opposite forces, no net moment about any
    // point), so linear and angular momentum stay at their initial values to round-off.
    // The semi-implicit dashpots integrate the spins with J + dt D: linear momentum is
    // exact, the angular momentum exact with that inertia, and the true one (with J)
    // drifts by O(dt) while the spins relax. The pairwise-implicit dashpots are equal and
    // opposite impulses at the contact point: both momenta exact with J.
    for (DashpotScheme scheme :
         {DashpotScheme::lagged, DashpotScheme::semi_implicit, DashpotScheme::pairwise_implicit}) {
        const bool lagged = scheme != DashpotScheme::semi_implicit; // J is the inertia
        Simulation sim = model_a_cluster(40, 1.0, 21, scheme);
        randomize_velocities(sim.particles(), 0.05, 22);
        sim.set_time_step(0.5 * sim.stable_time_step());
        sim.step();
        const auto conserved = [&] {
            return lagged ? angular_momentum(sim.particles()) : integrated_angular_momentum(sim);
        };
        const Vec2 p0 = linear_momentum(sim.particles());
        const double l0 = conserved(), true_l0 = angular_momentum(sim.particles());
        // Scales: sum m |v| and sum (m |x| |v| + J |omega|).
        double p_scale = 0.0, l_scale = 0.0;
        for (std::size_t k = 0; k < sim.particles().size(); ++k) {
            const auto& P = sim.particles();
            p_scale += P.mass[k] * norm(P.velocity[k]);
            l_scale += P.mass[k] * norm(P.position[k]) * norm(P.velocity[k]) +
                       P.inertia[k] * std::abs(P.spin[k]);
        }
        double worst_p = 0.0, worst_l = 0.0, worst_true_l = 0.0;
        for (int step = 0; step < 5000; ++step) {
            sim.step();
            worst_p = std::max(worst_p, norm(linear_momentum(sim.particles()) - p0));
            worst_l = std::max(worst_l, std::abs(conserved() - l0));
            worst_true_l =
                std::max(worst_true_l, std::abs(angular_momentum(sim.particles()) - true_l0));
        }
        std::printf("[measured] %s dashpots, momentum drift over 5000 steps: linear %.2e, "
                    "angular %.2e (with J: %.2e) (relative to sum m|v|, sum m|x||v| + J|w|)\n",
                    scheme == DashpotScheme::lagged          ? "lagged"
                    : scheme == DashpotScheme::semi_implicit ? "semi-implicit"
                                                             : "pairwise-implicit",
                    worst_p / p_scale, worst_l / l_scale, worst_true_l / l_scale);
        EXPECT_LE(worst_p, 1e-12 * p_scale);
        EXPECT_LE(worst_l, 1e-12 * l_scale);
        EXPECT_EQ(sim.intact_bond_count(), sim.bonds().size());
    }
}

namespace {

// A damped 30-disk cluster (random velocities, rigid motion removed) over 20000 steps at
// half its automatic step: the energy at the end over E0, how many 200-step windows it
// rose over by more than 1e-9 E0, and whether it ever exceeded E0.
struct DampedDecay {
    double energy_ratio = 0.0;
    int rises = 0;
    bool exceeded_start = false;
    double time_step = 0.0;
};

DampedDecay damped_decay(DashpotScheme scheme) {
    Simulation sim = model_a_cluster(30, 1.0, 31, scheme);
    randomize_velocities(sim.particles(), 1e-3, 32);
    remove_rigid_motion(sim.particles());
    sim.set_time_step(0.5 * sim.stable_time_step());
    const double e0 = step_and_energy(sim);
    double window_start = e0, energy = e0;
    DampedDecay out;
    for (int step = 1; step <= 20000; ++step) {
        energy = step_and_energy(sim);
        out.exceeded_start = out.exceeded_start || energy > e0 * (1.0 + 1e-12);
        if (step % 200 == 0) {
            out.rises += energy > window_start + 1e-9 * e0;
            window_start = energy;
        }
    }
    out.energy_ratio = energy / e0;
    out.time_step = sim.time_step();
    return out;
}

} // namespace

TEST(MechanicsValidation, EnergyConservedWithoutDampingAndDecaysWithIt) {
    const SingleThread serial;
    // 30 bonded disks, small random velocities (1e-3 m/s, strains ~1e-7), dt = 0.5 x the
    // automatic step. beta = 0: E = (1/2) v(n-1/2) M v(n+1/2) + U(x_n) is constant up to
    // the geometric nonlinearity. beta = 1 (rigid-body motion removed, since dashpots
    // cannot damp it): E falls, never rises above its start, and does not rise over any
    // window of 200 steps by more than 1e-9 E0. It levels off near 1e-5 E0: the
    // velocities given are those of the half step before the first, so the first step
    // adds k_s v_s dt to each shear spring (and k_theta (w_j - w_i) dt to each
    // rotational one) while the total-form normal spring starts at zero. That self-stress
    // stays locked in (its energy scales as dt^2: a quarter at half the step), and on the
    // plateau E wiggles by ~1e-6 of itself (the incremental shear spring under a
    // self-stress is not exactly the potential sum F^2/2k), hence the 1e-9 E0 allowance.
    {
        Simulation sim = model_a_cluster(30, 0.0, 31, DashpotScheme::lagged);
        randomize_velocities(sim.particles(), 1e-3, 32);
        sim.set_time_step(0.5 * sim.stable_time_step());
        const double e0 = step_and_energy(sim);
        double worst = 0.0;
        for (int step = 0; step < 20000; ++step)
            worst = std::max(worst, std::abs(step_and_energy(sim) - e0));
        std::printf("[measured] undamped 30-disk cluster, 20000 steps at 0.5 dt_auto: "
                    "max |E - E0| / E0 = %.2e\n",
                    worst / e0);
        EXPECT_LE(worst, 1e-6 * e0);
    }
    const DampedDecay damped = damped_decay(DashpotScheme::lagged);
    std::printf("[measured] damped 30-disk cluster: E / E0 = %.2e after 20000 steps, "
                "%d of 100 windows rose\n",
                damped.energy_ratio, damped.rises);
    EXPECT_FALSE(damped.exceeded_start);
    EXPECT_EQ(damped.rises, 0);
    EXPECT_LT(damped.energy_ratio, 1e-4);
}

TEST(MechanicsValidation, SemiImplicitDashpotsNeverAddEnergy) {
    const SingleThread serial;
    // The test above with the semi-implicit dashpots at half their own (larger) step:
    // the physical energy never rises above its start nor over a window, and decays to
    // the plateau of the self-stress the first step locks in (see above; it scales as
    // dt^2, and the step is several times larger: 1.0e-3 E0 measured).
    const DampedDecay damped = damped_decay(DashpotScheme::semi_implicit);
    std::printf("[measured] damped 30-disk cluster, semi-implicit dashpots at dt %.3e s: "
                "E / E0 = %.2e after 20000 steps, %d of 100 windows rose\n",
                damped.time_step, damped.energy_ratio, damped.rises);
    EXPECT_FALSE(damped.exceeded_start);
    EXPECT_EQ(damped.rises, 0);
    EXPECT_LT(damped.energy_ratio, 1e-2);
}

TEST(MechanicsValidation, PairwiseImplicitDashpotsNeverAddEnergy) {
    const SingleThread serial;
    // The same with the pairwise-implicit dashpots at half their own step (3-4 times the
    // semi-implicit one): each pair's backward Euler update only takes kinetic energy.
    const DampedDecay damped = damped_decay(DashpotScheme::pairwise_implicit);
    const DampedDecay semi = damped_decay(DashpotScheme::semi_implicit);
    std::printf("[measured] damped 30-disk cluster, pairwise-implicit dashpots at dt %.3e s "
                "(%.2f x the semi-implicit step): E / E0 = %.2e after 20000 steps, %d of 100 "
                "windows rose\n",
                damped.time_step, damped.time_step / semi.time_step, damped.energy_ratio,
                damped.rises);
    EXPECT_GT(damped.time_step, 2.0 * semi.time_step);
    EXPECT_FALSE(damped.exceeded_start);
    EXPECT_EQ(damped.rises, 0);
    EXPECT_LT(damped.energy_ratio, 1e-2);
}

TEST(MechanicsValidation, OneAndTwoThreadsBitIdentical) {
    // 300 bonded disks (model A radii) between four walls, right and top servo-controlled,
    // random velocities of 5 m/s: bonds break, contacts form, walls move. Every sum is
    // gathered in a fixed order, so 1 and 2 threads must agree bit for bit.
    const auto disks = tangent_cluster(uniform_radii(300, 0.5e-3, 2.5e-3, 41), 0.02e-3);
    double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
    for (const auto& d : disks) {
        x0 = std::min(x0, d.centre.x - d.radius);
        x1 = std::max(x1, d.centre.x + d.radius);
        y0 = std::min(y0, d.centre.y - d.radius);
        y1 = std::max(y1, d.centre.y + d.radius);
    }
    Walls walls;
    const auto set = [&](WallSide side, double position, WallControl control, double target) {
        walls[side].active = true;
        walls[side].position = position;
        walls[side].control = control;
        walls[side].target_stress = target;
    };
    set(WallSide::left, x0 + 0.1e-3, WallControl::fixed, 0.0);
    set(WallSide::bottom, y0 + 0.1e-3, WallControl::fixed, 0.0);
    set(WallSide::right, x1 - 0.1e-3, WallControl::servo, 10e6);
    set(WallSide::top, y1 - 0.1e-3, WallControl::servo, 5e6);
    for (DashpotScheme scheme : {DashpotScheme::semi_implicit, DashpotScheme::pairwise_implicit}) {
        SCOPED_TRACE(scheme == DashpotScheme::semi_implicit ? "semi-implicit"
                                                            : "pairwise-implicit");
        MechanicsParameters params = parameters(1.0, false, scheme);
        params.servo.max_step = 0.01 * 0.5e-3;
        params.parallel_min_items = 1; // every loop really splits across the threads

        const auto run = [&](int threads) {
            omp_set_num_threads(threads);
            EXPECT_EQ(omp_get_max_threads(), threads);
            Simulation sim(make_particles(disks, density, thickness), walls, params);
            sim.bond_touching_pairs(1e-9);
            randomize_velocities(sim.particles(), 5.0, 42);
            sim.set_time_step(0.5 * sim.stable_time_step());
            sim.run(400);
            return sim;
        };
        const int original = omp_get_max_threads();
        const Simulation one = run(1);
        const Simulation two = run(2);
        omp_set_num_threads(original);

        ASSERT_GT(one.cracks().size(), 0u); // the run did exercise breakage
        ASSERT_LT(one.intact_bond_count(), one.bonds().size());
        std::printf("[measured] determinism run: %zu cracks, %zu of %zu bonds intact, %zu "
                    "contacts, %zu wall contacts\n",
                    one.cracks().size(), one.intact_bond_count(), one.bonds().size(),
                    one.contacts().size(), one.wall_contacts().size());
        const auto& a = one.particles();
        const auto& b = two.particles();
        ASSERT_EQ(a.size(), b.size());
        int differences = 0;
        for (std::size_t k = 0; k < a.size(); ++k) {
            differences += !(a.position[k] == b.position[k]) + !(a.velocity[k] == b.velocity[k]) +
                           !(a.force[k] == b.force[k]) + (a.rotation[k] != b.rotation[k]) +
                           (a.spin[k] != b.spin[k]) + (a.moment[k] != b.moment[k]);
        }
        ASSERT_EQ(one.bonds().size(), two.bonds().size());
        for (std::size_t k = 0; k < one.bonds().size(); ++k) {
            const Bond &p = one.bonds()[k], &q = two.bonds()[k];
            differences += (p.normal_force != q.normal_force) + (p.shear_force != q.shear_force) +
                           (p.moment != q.moment) + (p.intact != q.intact);
        }
        ASSERT_EQ(one.contacts().size(), two.contacts().size());
        for (std::size_t k = 0; k < one.contacts().size(); ++k) {
            const Contact &p = one.contacts()[k], &q = two.contacts()[k];
            differences += (p.i != q.i) + (p.j != q.j) + (p.normal_force != q.normal_force) +
                           (p.shear_force != q.shear_force);
        }
        ASSERT_EQ(one.cracks().size(), two.cracks().size());
        for (std::size_t k = 0; k < one.cracks().size(); ++k) {
            const Crack &p = one.cracks()[k], &q = two.cracks()[k];
            differences += (p.bond != q.bond) + (p.step != q.step) + (p.energy != q.energy) +
                           !(p.position == q.position);
        }
        for (WallSide side : all_wall_sides)
            differences += (one.walls()[side].position != two.walls()[side].position) +
                           (one.walls()[side].normal_force != two.walls()[side].normal_force);
        EXPECT_EQ(differences, 0);
    }
}

TEST(MechanicsValidation, ServoWallsHoldTargetStresses) {
    const SingleThread serial;
    // A bonded hexagonal block of 10 x 7 disks (r = 1 mm) between four walls: left and
    // bottom fixed, right and top servo-controlled to 10 and 5 MPa. At equilibrium the
    // servo walls hold their targets and, by force balance, the fixed walls carry the same.
    const double r = 1e-3;
    Particles p;
    const int nx = 10, ny = 7;
    for (int row = 0; row < ny; ++row)
        for (int col = 0; col < nx; ++col)
            p.add({2.0 * r * col + (row % 2) * r, std::sqrt(3.0) * r * row}, r, density, thickness);
    Walls walls;
    walls[WallSide::left] = {true, WallControl::fixed, -r, 0.0, 0.0, 0.0, 0.0, 0.0};
    walls[WallSide::bottom] = {true, WallControl::fixed, -r, 0.0, 0.0, 0.0, 0.0, 0.0};
    walls[WallSide::right] = {true, WallControl::servo, 2.0 * r * nx, 0.0, 10e6, 0.0, 0.0, 0.0};
    walls[WallSide::top] = {
        true, WallControl::servo, std::sqrt(3.0) * r * (ny - 1) + r, 0.0, 5e6, 0.0, 0.0, 0.0};
    MechanicsParameters params = parameters(1.0, false);
    params.servo.max_step = 1e-3 * r;
    Simulation sim(std::move(p), walls, params);
    sim.bond_touching_pairs(1e-9);
    ASSERT_EQ(sim.bonds().size(), 9u * 7u + 6u * 19u); // 9 per row, 19 between rows
    sim.set_time_step(0.5 * sim.stable_time_step());
    sim.run(20000);
    for (WallSide side : all_wall_sides)
        std::printf("[measured] servo block: %s wall stress %.5e Pa\n", wall_name(side),
                    sim.wall_stress(side));
    EXPECT_NEAR(sim.wall_stress(WallSide::right), 10e6, 0.01 * 10e6);
    EXPECT_NEAR(sim.wall_stress(WallSide::top), 5e6, 0.01 * 5e6);
    EXPECT_NEAR(sim.wall_stress(WallSide::left), 10e6, 0.01 * 10e6);
    EXPECT_NEAR(sim.wall_stress(WallSide::bottom), 5e6, 0.01 * 5e6);
    EXPECT_EQ(sim.intact_bond_count(), sim.bonds().size());
    // At rest: the kinetic energy is a tiny part of the strain energy stored in the block
    // (about sigma^2 / 2E x volume ~ 0.1 J).
    EXPECT_LT(sim.kinetic_energy(), 1e-6 * bond_spring_energy(sim.bonds()));
}
