// The stress analysis (E21 particle stresses, E22 maps; spec section 11) against the
// Kirsch solution: a bonded specimen with a central hole, brought by the servo walls to
// the far-field stresses (10, 5) MPa, mapped at 1 mm and compared with Kirsch at 2, 3 and
// 4 hole radii along the x and y axes. docs/stress-maps.md records the measured errors.

#include "analysis/kirsch_comparison.hpp"
#include "analysis/particle_stress.hpp"
#include "analysis/stress_map.hpp"
#include "core/constants.hpp"
#include "scenarios/confinement.hpp"
#include "scenarios/specimen_setup.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <vector>

using namespace hfdem;

namespace {

constexpr double width = 0.1; // m, square specimen
constexpr double a = 0.01;    // m, hole radius (20 mm borehole)
constexpr double r_min = 0.75e-3, r_max = 1.5e-3;
constexpr double stress_x = 10e6, stress_y = 5e6; // Pa, far field (compression positive)

// 100 x 100 mm, hole 20 mm, r 0.75-1.5 mm: about 2100 particles (r 0.5-1.0 mm takes about
// five times as long for no smaller error, docs/stress-maps.md). Unbreakable bonds: the
// test is of elasticity. The targets rise over 40000 steps, several periods of the
// specimen's lowest mode, so the walls hardly set it ringing (measured: 72500 steps in all;
// 92500 with the default ramp of 20000 steps, which rings). The walls may move at 1 m/s
// (the default cap of 0.1 m/s spares edge bonds, unbreakable here). Equilibrium at 2 %
// (default 1 %).
CaseConfig kirsch_case() {
    CaseConfig config;
    config.packing.shape.width = width;
    config.packing.shape.height = width;
    config.packing.shape.borehole_diameter = 2.0 * a;
    config.packing.radius_min = r_min;
    config.packing.radius_max = r_max;
    config.packing.seed = 1;
    config.rock.tensile_strength = 1e30;
    config.rock.shear_strength = 1e30;
    config.confinement.stress_x = stress_x;
    config.confinement.stress_y = stress_y;
    config.confinement.ramp_steps = 40000;
    config.confinement.max_wall_speed = 1.0;
    config.confinement.tolerance = 0.02;
    config.confinement.max_steps = 200000;
    return config;
}

// The hole and the far field of Kirsch's solution (analysis/kirsch_comparison.hpp).
KirschProblem kirsch_problem() {
    return {{0.5 * width, 0.5 * width}, a, stress_x, stress_y};
}

Vec2 centre() {
    return {0.5 * width, 0.5 * width};
}

// The map at 1 mm over the specimen and a 10 mm margin, from E21 with the given shear
// weight.
StressMap map(const Simulation& sim, double shear_weight) {
    const auto stress = particle_stresses(sim, shear_weight);
    const Particles& p = sim.particles();
    return stress_map(p.position, p.radius, stress, {{-0.01, -0.01}, 1e-3, 121, 121});
}

// The walls reach the far field, and Love's mean stress of the records balances them.
void check_walls_and_records(const Simulation& sim, const ConfinementOutcome& out) {
    EXPECT_TRUE(out.converged);
    std::printf("confined in %lld steps; walls L %.3f R %.3f B %.3f T %.3f MPa\n",
                static_cast<long long>(out.steps), sim.wall_stress(WallSide::left) / 1e6,
                sim.wall_stress(WallSide::right) / 1e6, sim.wall_stress(WallSide::bottom) / 1e6,
                sim.wall_stress(WallSide::top) / 1e6);
    // The mean stress over the box by Love's formula (compression positive):
    // (1 / A) sum over records of |l| (F_n n (x) n - F_s sym(n (x) s)), l the branch vector
    // (centre to centre; centre to wall for a wall contact). At equilibrium it is the
    // boundary traction: the wall stresses. This checks the records E21 reads and the
    // sign of their forces against the walls, independently of E21.
    const Particles& p = sim.particles();
    double lxx = 0.0, lyy = 0.0, lxy = 0.0;
    const auto add = [&](Vec2 n, double lever, double fn, double fs) {
        const Vec2 s = perp(n);
        lxx += lever * (fn * n.x * n.x - fs * n.x * s.x);
        lyy += lever * (fn * n.y * n.y - fs * n.y * s.y);
        lxy += lever * (fn * n.x * n.y - 0.5 * fs * (n.x * s.y + n.y * s.x));
    };
    const auto add_pair = [&](std::int32_t i, std::int32_t j, double fn, double fs) {
        const Vec2 l =
            p.position[static_cast<std::size_t>(j)] - p.position[static_cast<std::size_t>(i)];
        add(l / norm(l), norm(l), fn, fs);
    };
    for (const Bond& b : sim.bonds())
        add_pair(b.i, b.j, b.normal_force, b.shear_force);
    for (const Contact& c : sim.contacts())
        if (c.normal_force != 0.0 || c.shear_force != 0.0)
            add_pair(c.i, c.j, c.normal_force, c.shear_force);
    for (const WallContact& w : sim.wall_contacts())
        add(inward_normal(w.side),
            distance_from_wall(w.side, sim.walls()[w.side],
                               p.position[static_cast<std::size_t>(w.particle)]),
            w.normal_force, w.shear_force);
    const double box = sim.wall_length(WallSide::bottom) * sim.wall_length(WallSide::left);
    const double wall_x =
        0.5 * (sim.wall_stress(WallSide::left) + sim.wall_stress(WallSide::right));
    const double wall_y =
        0.5 * (sim.wall_stress(WallSide::bottom) + sim.wall_stress(WallSide::top));
    std::printf("Love mean over the box: %.3f %.3f %.3f MPa; walls %.3f %.3f MPa\n",
                lxx / box / 1e6, lyy / box / 1e6, lxy / box / 1e6, wall_x / 1e6, wall_y / 1e6);
    EXPECT_NEAR(lxx / box, wall_x, 0.01 * wall_x);
    EXPECT_NEAR(lyy / box, wall_y, 0.01 * wall_y);
    EXPECT_NEAR(lxy / box, 0.0, 0.01 * wall_x);
    EXPECT_NEAR(wall_x, stress_x, 0.02 * stress_x);
    EXPECT_NEAR(wall_y, stress_y, 0.02 * stress_y);
}

void check_specimen_mean(const Simulation& sim) {
    // The mean over the material of the true stress is the box mean (the walls) times
    // A_box / A_material (the hole carries nothing). Weighting each particle's E21 stress
    // by its area: the mean part (sxx + syy) / 2 is within 3 % of that for either shear
    // weight (the normal springs carry it); the deviator (sxx - syy) / 2 is within 10 % with
    // the Love weight 0.5, while the spec's E21 (weight 1) overstates it (measured +37 to +39 %,
    // docs/stress-maps.md): its shear term counts the shear forces twice as much as the
    // mean-stress theorem does.
    const Particles& p = sim.particles();
    const double box = sim.wall_length(WallSide::bottom) * sim.wall_length(WallSide::left);
    const double scale = box / (box - pi * a * a);
    const double wall_x =
        0.5 * (sim.wall_stress(WallSide::left) + sim.wall_stress(WallSide::right));
    const double wall_y =
        0.5 * (sim.wall_stress(WallSide::bottom) + sim.wall_stress(WallSide::top));
    const double mean_expected = 0.5 * (wall_x + wall_y) * scale;
    const double dev_expected = 0.5 * (wall_x - wall_y) * scale;
    for (const double weight : {1.0, 0.5}) {
        const auto stress = particle_stresses(sim, weight);
        double sxx = 0.0, syy = 0.0, area = 0.0;
        for (std::size_t k = 0; k < p.size(); ++k) {
            const double ak = p.radius[k] * p.radius[k];
            sxx += ak * stress[k].sxx;
            syy += ak * stress[k].syy;
            area += ak;
        }
        sxx /= area;
        syy /= area;
        const double mean = 0.5 * (sxx + syy), dev = 0.5 * (sxx - syy);
        std::printf("shear weight %.1f: specimen mean sxx %.3f syy %.3f MPa; mean part %+.1f %%, "
                    "deviator %+.1f %%\n",
                    weight, sxx / 1e6, syy / 1e6, 100.0 * (mean / mean_expected - 1.0),
                    100.0 * (dev / dev_expected - 1.0));
        EXPECT_NEAR(mean, mean_expected, 0.03 * mean_expected) << "weight " << weight;
        if (weight == 0.5) {
            EXPECT_NEAR(dev, dev_expected, 0.1 * dev_expected);
        }
    }
}

void check_against_kirsch(const Simulation& sim) {
    // Map points within +-15 degrees of the axis on both sides of the hole and within
    // +-a/4 of the radius (102 to 206 points), in polar components, averaged; Kirsch
    // averaged over the same points. Tolerances from seeds 1-5 of this set-up
    // (docs/stress-maps.md): within 2.5 MPa at every value and, over the 12 values, 1.3 MPa
    // rms for the spec's E21 (measured: worst 2.09, rms 1.04-1.11 MPa) and 0.9 MPa rms for
    // the Love weight 0.5 (worst 1.97, rms 0.52-0.74 MPa). The worst values with weight 0.5
    // are the hoop stress at 3 a on the y axis, 0.8-2.0 MPa low in every seed: the packing's
    // fill fronts from the hole and from the outline meet there, in a looser ring (3.7-3.8
    // bonds per particle against 4.2-4.7 elsewhere).
    struct Case {
        double weight, max_error, rms_error;
    };
    for (const Case c : {Case{1.0, 2.5e6, 1.3e6}, Case{0.5, 2.5e6, 0.9e6}}) {
        const StressMap m = map(sim, c.weight);
        const KirschComparison comparison = compare_with_kirsch(m, kirsch_problem());
        double hoop_at_2a[2] = {0.0, 0.0}, kirsch_hoop_at_2a[2] = {0.0, 0.0}; // x, y axis
        for (const KirschSector& k : comparison.sectors) {
            const double radii = k.radius_factor;
            const bool y_axis = k.y_axis;
            const int n = k.points;
            EXPECT_EQ(k.invalid_points, 0) << "at " << radii << " a";
            ASSERT_GT(n, 40);
            std::printf("weight %.1f, %.0f a on %s (%d points): sigma_r %6.3f (Kirsch %6.3f, "
                        "%+.3f)  sigma_theta %6.3f (Kirsch %6.3f, %+.3f) MPa\n",
                        c.weight, radii, y_axis ? "y" : "x", n, k.map.r / 1e6, k.kirsch.r / 1e6,
                        (k.map.r - k.kirsch.r) / 1e6, k.map.t / 1e6, k.kirsch.t / 1e6,
                        (k.map.t - k.kirsch.t) / 1e6);
            EXPECT_NEAR(k.map.r, k.kirsch.r, c.max_error) << "sigma_r at " << radii << " a";
            EXPECT_NEAR(k.map.t, k.kirsch.t, c.max_error) << "sigma_theta at " << radii << " a";
            if (radii == 2.0) {
                hoop_at_2a[y_axis ? 1 : 0] = k.map.t;
                kirsch_hoop_at_2a[y_axis ? 1 : 0] = k.kirsch.t;
            }
        }
        EXPECT_EQ(comparison.values, 12);
        const double rms = comparison.rms_error;
        std::printf("weight %.1f: rms error %.3f MPa over %d values\n", c.weight, rms / 1e6,
                    comparison.values);
        EXPECT_LT(rms, c.rms_error) << "weight " << c.weight;
        // The concentration itself: at 2 a Kirsch's hoop stress on the y axis exceeds the one
        // on the x axis by 5.69 MPa (sector means 12.20 and 6.52); the map must show it within
        // +-50 % (measured on seeds 1-5: +15 to +33 % with weight 1, -7 to +14 % with 0.5).
        const double contrast = kirsch_hoop_at_2a[1] - kirsch_hoop_at_2a[0];
        EXPECT_NEAR(hoop_at_2a[1] - hoop_at_2a[0], contrast, 0.5 * contrast)
            << "weight " << c.weight;
    }
}

void check_invalid_points(const Simulation& sim) {
    // IDW radius 4 r_max = 6 mm. No particle centre lies nearer the hole's centre than a
    // (the ring's centres are at a + r_ring), nor nearer the outline [0, 100] mm than
    // r_min: points within a - 6 mm = 4 mm of the centre, or more than 6 mm outside the
    // outline, reach none. Every point of the material (beyond the hole, inside the
    // outline) reaches some.
    const StressMap m = map(sim, 1.0);
    const auto& radius = sim.particles().radius;
    EXPECT_EQ(m.radius, 4.0 * *std::max_element(radius.begin(), radius.end())); // <= 4 r_max
    std::size_t invalid = 0;
    for (std::int32_t iy = 0; iy < m.grid.ny; ++iy)
        for (std::int32_t ix = 0; ix < m.grid.nx; ++ix) {
            const StressMapPoint& p = m.at(ix, iy);
            const Vec2 q = m.grid.point(ix, iy);
            const double r = norm(q - centre());
            const double outside = std::max({-q.x, q.x - width, -q.y, q.y - width});
            if (r < a - 4.0 * r_max || outside > 4.0 * r_max + 1e-9) {
                EXPECT_FALSE(p.valid) << q.x << " " << q.y;
            } else if (r > a && outside <= 0.0) {
                ASSERT_TRUE(p.valid) << q.x << " " << q.y;
                EXPECT_GE(p.principal.sigma_1, p.principal.sigma_2);
            }
            invalid += p.valid ? 0 : 1;
        }
    EXPECT_GT(invalid, 0u);
    EXPECT_EQ(m.valid_count() + invalid, m.points.size());
}

} // namespace

// One test, one confinement (the expensive part; gtest_discover_tests runs every TEST in
// a process of its own).
TEST(KirschStress, ConfinedSpecimenWithAHoleAgainstKirsch) {
    const CaseConfig config = kirsch_case();
    Specimen specimen = build_specimen(config, confinement_walls(config));
    const Simulation& sim = *specimen.simulation;
    const ConfinementOutcome out = confine_specimen(*specimen.simulation, config.confinement);
    {
        SCOPED_TRACE("walls and records");
        check_walls_and_records(sim, out);
    }
    {
        SCOPED_TRACE("specimen mean");
        check_specimen_mean(sim);
    }
    {
        SCOPED_TRACE("Kirsch along the axes");
        check_against_kirsch(sim);
    }
    {
        SCOPED_TRACE("invalid points");
        check_invalid_points(sim);
    }
}
