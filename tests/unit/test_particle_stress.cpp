// Stress per particle (E21), principal stresses and the IDW maps (E22) of spec section 11,
// against expectations derived by hand. Stresses are compression positive.

#include "analysis/particle_stress.hpp"
#include "analysis/stress_map.hpp"
#include "core/constants.hpp"
#include "model/particles.hpp"
#include "simulation/simulation.hpp"

#include <cmath>
#include <cstdint>
#include <gtest/gtest.h>
#include <omp.h>
#include <stdexcept>
#include <vector>

using namespace hfdem;

namespace {

constexpr double t = 0.5;     // thickness, m (not 1, so that a missing t shows)
constexpr double D = 1.5e-3;  // bond width, m
constexpr double F = 3.0e3;   // normal force, N (compression)
constexpr double Fs = 1.2e3;  // shear force, N
constexpr double rel = 1e-12; // round-off only

Bond bond(std::int32_t i, std::int32_t j, double fn, double fs, bool intact = true) {
    Bond b;
    b.i = i;
    b.j = j;
    b.width = D;
    b.normal_force = fn;
    b.shear_force = fs;
    b.intact = intact;
    return b;
}

void expect_tensor(const StressTensor& s, double sxx, double syy, double sxy, double scale) {
    EXPECT_NEAR(s.sxx, sxx, rel * scale);
    EXPECT_NEAR(s.syy, syy, rel * scale);
    EXPECT_NEAR(s.sxy, sxy, rel * scale);
}

// Two particles 2 mm apart along the unit vector n, particle 0 at (1, 2) mm.
std::vector<Vec2> pair_positions(Vec2 n) {
    const Vec2 a{1e-3, 2e-3};
    return {a, a + 2e-3 * n};
}
const std::vector<double> pair_radii = {1e-3, 1e-3};

} // namespace

TEST(ParticleStress, BondAlongXInCompressionGivesHalfItsStressToEachParticle) {
    // n = (1, 0): E21 gives sx = F / (D t), sy = txy = 0; each particle takes half.
    const auto x = pair_positions({1.0, 0.0});
    const std::vector<Bond> bonds = {bond(0, 1, F, 0.0)};
    const auto s = particle_stresses({x, pair_radii, bonds, {}, {}, t});
    ASSERT_EQ(s.size(), 2u);
    const double expected = F / (2.0 * D * t); // 2e6 Pa, compression positive
    EXPECT_NEAR(expected, 2.0e6, 1e-6);
    for (const StressTensor& p : s)
        expect_tensor(p, expected, 0.0, 0.0, expected);
}

TEST(ParticleStress, TensionGivesNegativeStress) {
    const auto x = pair_positions({0.0, 1.0});
    const std::vector<Bond> bonds = {bond(0, 1, -F, 0.0)};
    const auto s = particle_stresses({x, pair_radii, bonds, {}, {}, t});
    for (const StressTensor& p : s)
        expect_tensor(p, 0.0, -F / (2.0 * D * t), 0.0, F / (D * t));
}

TEST(ParticleStress, InclinedBondFollowsTheSpecsComponentsAndTheRotationOfTheBondStress) {
    // Centre line at 30 degrees, both springs loaded.
    const double theta = pi / 6.0;
    const double nx = std::cos(theta), ny = std::sin(theta);
    const auto x = pair_positions({nx, ny});
    const std::vector<Bond> bonds = {bond(0, 1, F, Fs)};
    const auto s = particle_stresses({x, pair_radii, bonds, {}, {}, t});
    // The spec's explicit expressions (section 11), halved.
    const double A = D * t;
    const double sx = (F * nx * nx + 2.0 * Fs * nx * ny) / A;
    const double sy = (F * ny * ny - 2.0 * Fs * nx * ny) / A;
    const double txy = (F * nx * ny - Fs * (nx * nx - ny * ny)) / A;
    // The same by rotating the bond's own stress state: on axes (n, s) it is
    // [[sigma, tau], [tau, 0]] with sigma = F / A, tau = -F_s / A; globally R T R^T with
    // R = [[nx, -ny], [ny, nx]].
    const double sigma = F / A, tau = -Fs / A;
    const double rx = sigma * nx * nx - 2.0 * tau * nx * ny;
    const double ry = sigma * ny * ny + 2.0 * tau * nx * ny;
    const double rxy = sigma * nx * ny + tau * (nx * nx - ny * ny);
    EXPECT_NEAR(sx, rx, rel * sigma);
    EXPECT_NEAR(sy, ry, rel * sigma);
    EXPECT_NEAR(txy, rxy, rel * sigma);
    // And with numbers: nx^2 = 3/4, ny^2 = 1/4, nx ny = sqrt(3)/4; F / A = 4 MPa,
    // F_s / A = 1.6 MPa: sx = 3 + 0.8 sqrt(3), sy = 1 - 0.8 sqrt(3), txy = sqrt(3) - 0.8 MPa.
    EXPECT_NEAR(sx, (3.0 + 0.8 * std::sqrt(3.0)) * 1e6, 1e-6);
    EXPECT_NEAR(sy, (1.0 - 0.8 * std::sqrt(3.0)) * 1e6, 1e-6);
    EXPECT_NEAR(txy, (std::sqrt(3.0) - 0.8) * 1e6, 1e-6);
    for (const StressTensor& p : s)
        expect_tensor(p, 0.5 * sx, 0.5 * sy, 0.5 * txy, sigma);
    // The single-interaction term is the unhalved tensor.
    expect_tensor(interaction_stress({nx, ny}, F, Fs, D, t), sx, sy, txy, sigma);
}

TEST(ParticleStress, EitherSenseOfTheCentreLineGivesTheSameTensor) {
    // The record (1, 0) instead of (0, 1): n and s both flip, E21 does not change.
    const double theta = 2.0;
    const auto x = pair_positions({std::cos(theta), std::sin(theta)});
    const std::vector<Bond> forward = {bond(0, 1, F, Fs)};
    const std::vector<Bond> backward = {bond(1, 0, F, Fs)};
    const auto a = particle_stresses({x, pair_radii, forward, {}, {}, t});
    const auto b = particle_stresses({x, pair_radii, backward, {}, {}, t});
    for (std::size_t p = 0; p < 2; ++p)
        expect_tensor(b[p], a[p].sxx, a[p].syy, a[p].sxy, F / (D * t));
}

TEST(ParticleStress, ShearForceAloneGivesPureShear) {
    // n = (1, 0), s = (0, 1): sx = sy = 0, txy = -F_s / (D t); halved per particle.
    // (-F_s s acts on particle 1: for F_s > 0 it is pushed towards -y and particle 0, the
    // one on the left, towards +y: a traction along +y on particle 0's +x side, i.e. a
    // positive tension-positive sigma_xy, so the compression-positive sxy is negative.)
    {
        const auto x = pair_positions({1.0, 0.0});
        const std::vector<Bond> bonds = {bond(0, 1, 0.0, Fs)};
        for (const StressTensor& p : particle_stresses({x, pair_radii, bonds, {}, {}, t}))
            expect_tensor(p, 0.0, 0.0, -Fs / (2.0 * D * t), Fs / (D * t));
    }
    {
        // Along y, n = (0, 1): nx^2 - ny^2 = -1, so txy = +F_s / (D t).
        const auto x = pair_positions({0.0, 1.0});
        const std::vector<Bond> bonds = {bond(0, 1, 0.0, Fs)};
        for (const StressTensor& p : particle_stresses({x, pair_radii, bonds, {}, {}, t}))
            expect_tensor(p, 0.0, 0.0, Fs / (2.0 * D * t), Fs / (D * t));
    }
    {
        // At 45 degrees the shear spring gives normal stresses: sx = -sy = F_s / (D t).
        const double h = std::sqrt(0.5);
        const auto x = pair_positions({h, h});
        const std::vector<Bond> bonds = {bond(0, 1, 0.0, Fs)};
        for (const StressTensor& p : particle_stresses({x, pair_radii, bonds, {}, {}, t}))
            expect_tensor(p, Fs / (2.0 * D * t), -Fs / (2.0 * D * t), 0.0, Fs / (D * t));
    }
}

TEST(ParticleStress, ContactsAndBrokenBondsCountAndUnloadedRecordsAddNothing) {
    // Particles 0, 1, 2 on a line along x, 2 mm apart; 3 far away.
    const std::vector<Vec2> x = {{0.0, 0.0}, {2e-3, 0.0}, {4e-3, 0.0}, {1.0, 1.0}};
    const std::vector<double> r(4, 1e-3);
    // A broken bond (0, 1) now carrying a contact force, a contact (1, 2), and unloaded
    // records: an apart contact whose particles coincide would have no centre line, but
    // adds nothing and must not be looked at.
    std::vector<Vec2> x_with_duplicate = x;
    x_with_duplicate.push_back(x[3]);
    std::vector<double> r5 = r;
    r5.push_back(1e-3);
    const std::vector<Bond> bonds = {bond(0, 1, F, 0.0, false), bond(2, 3, 0.0, 0.0)};
    Contact c;
    c.i = 1;
    c.j = 2;
    c.width = 2.0 * D;
    c.normal_force = F;
    Contact apart;
    apart.i = 3;
    apart.j = 4;
    apart.width = D;
    const std::vector<Contact> contacts = {c, apart};
    const auto s = particle_stresses({x_with_duplicate, r5, bonds, contacts, {}, t});
    const double from_bond = F / (2.0 * D * t), from_contact = F / (2.0 * 2.0 * D * t);
    expect_tensor(s[0], from_bond, 0.0, 0.0, from_bond);
    expect_tensor(s[1], from_bond + from_contact, 0.0, 0.0, from_bond);
    expect_tensor(s[2], from_contact, 0.0, 0.0, from_bond);
    expect_tensor(s[3], 0.0, 0.0, 0.0, from_bond);
    expect_tensor(s[4], 0.0, 0.0, 0.0, from_bond);
}

TEST(ParticleStress, WallContactIsAMirrorHalfBondOfWidthTwoR) {
    // A particle of radius r pressed by F against the left and right walls (inward normals
    // (1, 0) and (-1, 0)): each wall term is F / (2 r t), halved, so sxx = F / (2 r t), the
    // stress of a column of width 2 r carrying F. The bottom wall adds a shear force:
    // n = (0, 1), txy = -F_s (0 - 1) / (2 r t), halved.
    const double r = 0.8e-3;
    const std::vector<Vec2> x = {{5e-3, 5e-3}};
    const std::vector<double> radius = {r};
    WallContact left, right, bottom;
    left.side = WallSide::left;
    left.normal_force = F;
    right.side = WallSide::right;
    right.normal_force = F;
    bottom.side = WallSide::bottom;
    bottom.shear_force = Fs;
    const std::vector<WallContact> walls = {left, right, bottom};
    const auto s = particle_stresses({x, radius, {}, {}, walls, t});
    expect_tensor(s[0], F / (2.0 * r * t), 0.0, Fs / (2.0 * 2.0 * r * t), F / (r * t));
    // The top wall (n = (0, -1)) in compression gives syy = F / (2 r t) / 2.
    WallContact top;
    top.side = WallSide::top;
    top.normal_force = F;
    const std::vector<WallContact> top_only = {top};
    expect_tensor(particle_stresses({x, radius, {}, {}, top_only, t})[0], 0.0, F / (4.0 * r * t),
                  0.0, F / (r * t));
}

TEST(ParticleStress, BadRecordsAreRefused) {
    const auto x = pair_positions({1.0, 0.0});
    const std::vector<Bond> out_of_range = {bond(0, 2, F, 0.0)};
    EXPECT_THROW(particle_stresses({x, pair_radii, out_of_range, {}, {}, t}),
                 std::invalid_argument);
    const std::vector<Vec2> same = {{0.0, 0.0}, {0.0, 0.0}};
    const std::vector<Bond> loaded = {bond(0, 1, F, 0.0)};
    EXPECT_THROW(particle_stresses({same, pair_radii, loaded, {}, {}, t}), std::invalid_argument);
    const std::vector<double> one_radius = {1e-3};
    EXPECT_THROW(particle_stresses({x, one_radius, {}, {}, {}, t}), std::invalid_argument);
}

TEST(ParticleStress, SimulationOverloadReadsTheEnginesSpringForces) {
    // A bonded pair along x pushed together by 1 um: after one step the bond record holds
    // F_n = k_n (L0 - d) > 0 and both particles get F_n / (2 D t) in sxx.
    RockMaterial rock;
    rock.thickness = t;
    Particles p;
    p.add({0.0, 0.0}, 1e-3, rock.density, t);
    p.add({2e-3, 0.0}, 1e-3, rock.density, t);
    MechanicsParameters parameters;
    parameters.rock = rock;
    Simulation sim(std::move(p), Walls{}, parameters);
    sim.bond_touching_pairs(1e-9);
    ASSERT_EQ(sim.bonds().size(), 1u);
    sim.particles().position[1].x -= 1e-6;
    sim.set_time_step(1e-9);
    sim.step();
    const Bond& b = sim.bonds()[0];
    ASSERT_GT(b.normal_force, 0.0);
    const auto s = particle_stresses(sim);
    ASSERT_EQ(s.size(), 2u);
    for (const StressTensor& q : s) {
        EXPECT_NEAR(q.sxx, b.normal_force / (2.0 * b.width * t), 1e-9 * q.sxx);
        EXPECT_NEAR(q.syy, 0.0, 1e-9 * q.sxx);
    }
}

TEST(PrincipalStresses, KnownTensor) {
    // sxx = 10, syy = 4, sxy = 4 MPa: centre 7, radius sqrt(3^2 + 4^2) = 5: 12 and 2 MPa;
    // sigma_1 at a = atan(4 / 3) / 2 (the normal stress 7 + 3 cos 2a + 4 sin 2a is 12 there).
    const Principal p = principal_stresses({10e6, 4e6, 4e6});
    EXPECT_NEAR(p.sigma_1, 12e6, 1e-6);
    EXPECT_NEAR(p.sigma_2, 2e6, 1e-6);
    EXPECT_NEAR(p.angle_rad, 0.5 * std::atan(4.0 / 3.0), 1e-12);
    EXPECT_NEAR(7e6 + 3e6 * std::cos(2.0 * p.angle_rad) + 4e6 * std::sin(2.0 * p.angle_rad), 12e6,
                1e-6);
    // Negative shear mirrors the direction.
    EXPECT_NEAR(principal_stresses({10e6, 4e6, -4e6}).angle_rad, -0.5 * std::atan(4.0 / 3.0),
                1e-12);
    // Tension-dominated: sxx = -6, syy = 2, sxy = 0: sigma_1 = 2 along y (+90 degrees).
    const Principal q = principal_stresses({-6e6, 2e6, 0.0});
    EXPECT_DOUBLE_EQ(q.sigma_1, 2e6);
    EXPECT_DOUBLE_EQ(q.sigma_2, -6e6);
    EXPECT_DOUBLE_EQ(q.angle_rad, 0.5 * pi);
    // -0.0 shear must not give -90 degrees: the range is (-90, 90].
    EXPECT_DOUBLE_EQ(principal_stresses({-6e6, 2e6, -0.0}).angle_rad, 0.5 * pi);
    // Isotropic: angle 0.
    const Principal iso = principal_stresses({3e6, 3e6, 0.0});
    EXPECT_DOUBLE_EQ(iso.sigma_1, 3e6);
    EXPECT_DOUBLE_EQ(iso.sigma_2, 3e6);
    EXPECT_DOUBLE_EQ(iso.angle_rad, 0.0);
    // Pure shear at 45 degrees.
    const Principal shear = principal_stresses({0.0, 0.0, 5e6});
    EXPECT_DOUBLE_EQ(shear.sigma_1, 5e6);
    EXPECT_DOUBLE_EQ(shear.sigma_2, -5e6);
    EXPECT_NEAR(shear.angle_rad, 0.25 * pi, 1e-15);
}

namespace {

// A square lattice of particles of radius r, spacing h = 2 r, on [0, (n-1) h]^2, with the
// stress field f at each centre.
struct Lattice {
    std::vector<Vec2> position;
    std::vector<double> radius;
    std::vector<StressTensor> stress;
};

template <class Field> Lattice square_lattice(int n, double r, Field f) {
    Lattice l;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const Vec2 p{2.0 * r * x, 2.0 * r * y};
            l.position.push_back(p);
            l.radius.push_back(r);
            l.stress.push_back(f(p));
        }
    return l;
}

// E22 by brute force: every particle, no grid (the oracle of the bucket search). A node
// at the point itself gives its value (the limit d -> 0).
StressTensor idw_oracle(const Lattice& l, Vec2 p, double radius, double m) {
    double w_sum = 0.0;
    StressTensor s;
    for (std::size_t k = 0; k < l.position.size(); ++k) {
        const double d = norm(l.position[k] - p);
        if (d == 0.0)
            return l.stress[k];
        if (d > radius)
            continue;
        const double w = std::pow(d, -m);
        w_sum += w;
        s.sxx += w * l.stress[k].sxx;
        s.syy += w * l.stress[k].syy;
        s.sxy += w * l.stress[k].sxy;
    }
    return {s.sxx / w_sum, s.syy / w_sum, s.sxy / w_sum};
}

constexpr double r_lat = 0.5e-3;
constexpr int n_lat = 41; // 41 x 41 particles, 40 mm wide

StressTensor linear_field(Vec2 p) {
    // 1 MPa per mm in sxx along x, and other gradients in the other components.
    return {5e6 + 1e9 * p.x, 2e6 - 0.5e9 * p.y, 1e6 + 0.2e9 * (p.x + p.y)};
}

} // namespace

TEST(StressMap, ConstantFieldIsReproducedExactly) {
    const StressTensor c{7e6, -3e6, 1.5e6};
    const Lattice l = square_lattice(n_lat, r_lat, [&](Vec2) { return c; });
    // A grid over the lattice and a margin, not aligned with it (0.37 mm steps).
    const MapGrid grid{{-1e-3, -1e-3}, 0.37e-3, 115, 115};
    const StressMap map = stress_map(l.position, l.radius, l.stress, grid);
    EXPECT_DOUBLE_EQ(map.radius, 4.0 * r_lat);
    EXPECT_EQ(map.power, 1.0);
    ASSERT_EQ(map.points.size(), 115u * 115u);
    EXPECT_EQ(map.valid_count(), map.points.size()); // margin 1 mm < 4 r = 2 mm
    const Principal pc = principal_stresses(c);
    for (const StressMapPoint& p : map.points) {
        ASSERT_TRUE(p.valid);
        EXPECT_GT(p.particles, 0);
        expect_tensor(p.stress, c.sxx, c.syy, c.sxy, 1e7);
        EXPECT_NEAR(p.principal.sigma_1, pc.sigma_1, 1e-12 * 1e7);
        EXPECT_NEAR(p.principal.sigma_2, pc.sigma_2, 1e-12 * 1e7);
    }
}

TEST(StressMap, LinearFieldOnALattice) {
    const Lattice l = square_lattice(n_lat, r_lat, linear_field);
    const double h = 2.0 * r_lat;
    const double R = 4.0 * r_lat; // 2 lattice spacings
    const StressInterpolator idw(l.position, l.radius, l.stress);
    // Where the lattice is symmetric about the point (a node, a cell centre, an edge
    // midpoint, away from the border) the weighted centroid of the neighbours is the
    // point itself, so a linear field is reproduced exactly.
    for (const Vec2 q : {Vec2{20 * h, 20 * h}, Vec2{10.5 * h, 30.5 * h}, Vec2{7 * h, 25.5 * h}}) {
        const StressMapPoint p = idw.at(q);
        ASSERT_TRUE(p.valid);
        const StressTensor e = linear_field(q);
        expect_tensor(p.stress, e.sxx, e.syy, e.sxy, 1e8);
    }
    // Elsewhere in the interior (>= R from the border) Shepard's weights give
    // Z(p) = Z_lin(p) + grad Z . (c(p) - p), c the weighted centroid of the neighbours
    // within R: a linear field is not reproduced exactly. A scan of one lattice cell at
    // h / 200 (the offset c - p is periodic in the interior) gives |c - p| <= 0.132 h; the
    // error of each component, over its gradient's magnitude, is asserted below 0.14 h
    // (0.14 MPa for sxx, which changes by 1 MPa per mm here).
    const double grad_sxx = 1e9, grad_syy = 0.5e9, grad_sxy = 0.2e9 * std::sqrt(2.0);
    double worst = 0.0;
    for (int a = 0; a < 29; ++a)
        for (int b = 0; b < 29; ++b) {
            const Vec2 q{R + a * 1.234 * h, R + b * 1.234 * h};
            const StressMapPoint p = idw.at(q);
            ASSERT_TRUE(p.valid);
            const StressTensor e = linear_field(q);
            worst = std::max({worst, std::abs(p.stress.sxx - e.sxx) / grad_sxx,
                              std::abs(p.stress.syy - e.syy) / grad_syy,
                              std::abs(p.stress.sxy - e.sxy) / grad_sxy});
            // And the bucket grid finds exactly the particles the brute force finds.
            const StressTensor o = idw_oracle(l, q, R, 1.0);
            expect_tensor(p.stress, o.sxx, o.syy, o.sxy, 1e8);
        }
    EXPECT_LT(worst, 0.14 * h) << "worst |error| / |grad| = " << worst / h << " h";
}

TEST(StressMap, MatchesTheBruteForceNearTheBorderAndForOtherPowers) {
    const Lattice l = square_lattice(21, r_lat, linear_field);
    for (const double m : {1.0, 2.0, 0.0}) {
        IdwParameters parameters;
        parameters.power = m;
        parameters.radius_factor = 3.0;
        const StressInterpolator idw(l.position, l.radius, l.stress, parameters);
        EXPECT_DOUBLE_EQ(idw.radius(), 3.0 * r_lat);
        for (int k = 0; k < 50; ++k) {
            const Vec2 q{-1e-3 + 0.47e-3 * k, 21e-3 - 0.43e-3 * k};
            const StressMapPoint p = idw.at(q);
            const StressTensor o = idw_oracle(l, q, 3.0 * r_lat, m);
            if (!p.valid) {
                EXPECT_TRUE(std::isnan(o.sxx)); // the oracle divides 0 by 0
                continue;
            }
            expect_tensor(p.stress, o.sxx, o.syy, o.sxy, 1e8);
        }
    }
}

TEST(StressMap, AParticleAtThePointGivesItsOwnValue) {
    const Lattice l = square_lattice(11, r_lat, linear_field);
    const StressInterpolator idw(l.position, l.radius, l.stress);
    const Vec2 q = l.position[5 * 11 + 3];
    const StressMapPoint p = idw.at(q);
    ASSERT_TRUE(p.valid);
    EXPECT_EQ(p.stress.sxx, l.stress[5 * 11 + 3].sxx);
    EXPECT_EQ(p.stress.syy, l.stress[5 * 11 + 3].syy);
    EXPECT_EQ(p.stress.sxy, l.stress[5 * 11 + 3].sxy);
}

TEST(StressMap, PointsWithoutParticlesAreFlaggedInvalid) {
    // A lattice (nodes every 1 mm) with a hole of radius 5.5 mm at its centre (20, 20) mm:
    // the nearest nodes left are (26, 20), (24, 24) and their mirror images, so (20, 20)
    // and (22.9, 20) mm have no particle within 4 r = 2 mm. Nor have points 3 mm or more
    // outside the lattice, one far away, and one that is not a point at all.
    Lattice l;
    const Lattice full = square_lattice(n_lat, r_lat, [](Vec2) { return StressTensor{1e6, 0, 0}; });
    const Vec2 centre{20e-3, 20e-3};
    for (std::size_t k = 0; k < full.position.size(); ++k)
        if (norm(full.position[k] - centre) > 5.5e-3) {
            l.position.push_back(full.position[k]);
            l.radius.push_back(full.radius[k]);
            l.stress.push_back(full.stress[k]);
        }
    const StressInterpolator idw(l.position, l.radius, l.stress);
    for (const Vec2 q : {centre, Vec2{centre.x + 2.9e-3, centre.y}, Vec2{-3e-3, 10e-3},
                         Vec2{10e-3, 43.1e-3}, Vec2{1e3, -1e3}, Vec2{std::nan(""), 0.0}}) {
        const StressMapPoint p = idw.at(q);
        EXPECT_FALSE(p.valid) << q.x << " " << q.y;
        EXPECT_EQ(p.particles, 0);
        EXPECT_TRUE(std::isnan(p.stress.sxx) && std::isnan(p.stress.syy) &&
                    std::isnan(p.stress.sxy));
        EXPECT_TRUE(std::isnan(p.principal.sigma_1) && std::isnan(p.principal.sigma_2) &&
                    std::isnan(p.principal.angle_rad));
    }
    // (24.5, 20) mm lies 1.5 mm from (26, 20) mm.
    EXPECT_TRUE(idw.at({centre.x + 4.5e-3, centre.y}).valid);
    // On a map, the flagged points are exactly those without a particle within 2 mm
    // (brute force), and they are counted.
    const MapGrid grid{{0.0, 0.0}, 1e-3, 41, 41};
    const StressMap map = stress_map(l.position, l.radius, l.stress, grid);
    std::size_t invalid = 0;
    for (std::int32_t iy = 0; iy < grid.ny; ++iy)
        for (std::int32_t ix = 0; ix < grid.nx; ++ix) {
            const StressMapPoint& p = map.at(ix, iy);
            bool any_near = false;
            for (const Vec2 x : l.position)
                any_near = any_near || norm(x - grid.point(ix, iy)) <= 2e-3;
            EXPECT_EQ(p.valid, any_near) << ix << " " << iy;
            invalid += p.valid ? 0 : 1;
        }
    EXPECT_EQ(map.valid_count() + invalid, map.points.size());
    EXPECT_GT(invalid, 0u);
}

TEST(StressMap, NoParticlesAndBadArguments) {
    const std::vector<Vec2> none;
    const std::vector<double> no_radius;
    const std::vector<StressTensor> no_stress;
    const StressMap empty = stress_map(none, no_radius, no_stress, {{0.0, 0.0}, 1e-3, 3, 2});
    EXPECT_EQ(empty.points.size(), 6u);
    EXPECT_EQ(empty.valid_count(), 0u);
    const Lattice l = square_lattice(3, r_lat, linear_field);
    EXPECT_THROW(stress_map(l.position, l.radius, no_stress, {{0.0, 0.0}, 1e-3, 3, 2}),
                 std::invalid_argument);
    EXPECT_THROW(stress_map(l.position, l.radius, l.stress, {{0.0, 0.0}, 0.0, 3, 2}),
                 std::invalid_argument);
    EXPECT_THROW(stress_map(l.position, l.radius, l.stress, {{0.0, 0.0}, 1e-3, -1, 2}),
                 std::invalid_argument);
    IdwParameters bad;
    bad.power = -1.0;
    EXPECT_THROW(StressInterpolator(l.position, l.radius, l.stress, bad), std::invalid_argument);
    bad = {};
    bad.radius_factor = 0.0;
    EXPECT_THROW(StressInterpolator(l.position, l.radius, l.stress, bad), std::invalid_argument);
}

TEST(StressMap, LayoutAndThreadCountIndependence) {
    const Lattice l = square_lattice(n_lat, r_lat, linear_field);
    // 100 x 70 points (above the one-thread threshold), x fastest.
    const MapGrid grid{{0.1e-3, 0.2e-3}, 0.4e-3, 100, 70};
    EXPECT_EQ(grid.point(3, 2).x, 0.1e-3 + 0.4e-3 * 3);
    EXPECT_EQ(grid.point(3, 2).y, 0.2e-3 + 0.4e-3 * 2);
    const int saved = omp_get_max_threads();
    omp_set_num_threads(1);
    const StressMap one = stress_map(l.position, l.radius, l.stress, grid);
    omp_set_num_threads(2);
    const StressMap two = stress_map(l.position, l.radius, l.stress, grid);
    omp_set_num_threads(saved);
    const StressInterpolator idw(l.position, l.radius, l.stress);
    for (std::int32_t iy = 0; iy < grid.ny; ++iy)
        for (std::int32_t ix = 0; ix < grid.nx; ++ix) {
            const std::size_t k = one.index(ix, iy);
            EXPECT_EQ(k, static_cast<std::size_t>(iy) * 100u + static_cast<std::size_t>(ix));
            ASSERT_EQ(one.points[k].valid, two.points[k].valid);
            if (!one.points[k].valid)
                continue;
            EXPECT_EQ(one.points[k].stress.sxx, two.points[k].stress.sxx);
            EXPECT_EQ(one.points[k].stress.sxy, two.points[k].stress.sxy);
            EXPECT_EQ(one.points[k].stress.syy, idw.at(grid.point(ix, iy)).stress.syy);
        }
}
