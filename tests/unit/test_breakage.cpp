// Bond breakage, crack mode and crack record (spec section 3, E8-E12), by hand.

#include "core/constants.hpp"
#include "fracture/crack.hpp"
#include "model/particles.hpp"
#include "simulation/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <limits>

using namespace hfdem;

namespace {

constexpr double density = 2620.0;
constexpr double thickness = 1.0;

// Pair r_i = 1 mm, r_j = 3 mm, default rock (E_p = 66 GPa, alpha = 0.55,
// sigma_c = 15.8 MPa, tau_c = 157.5 MPa):
//   D = 3 mm, D t = 3e-3 m^2, k_n = 49.5e9 N/m, k_s = 27.225e9 N/m (E1-E4);
//   tensile failure at F_n = -sigma_c D t = -47400 N, a stretch of
//   47400 / 49.5e9 = 9.575758e-7 m; shear failure at |F_s| = tau_c D t = 472500 N.
constexpr double ri = 1e-3, rj = 3e-3, length = 4e-3, width = 3e-3;
constexpr double kn = 49.5e9, ks = 27.225e9;
constexpr double sigma_c = 15.8e6, tau_c = 157.5e6;
constexpr double area = width * thickness;
constexpr double critical_stretch = sigma_c * area / kn;
constexpr double critical_shear = tau_c * area;

const Vec2 n30{std::sqrt(3.0) / 2.0, 0.5};

MechanicsParameters parameters(double beta) {
    MechanicsParameters p;
    p.damping.beta = beta;
    return p;
}

// i at `origin`, j touching along n30 then displaced by `stretch` along n30; bonded at
// the touching distance, at rest.
Simulation stretched_pair(double stretch, double beta = 0.0, Vec2 origin = {2e-3, -1e-3}) {
    Particles p;
    p.add(origin, ri, density, thickness);
    p.add(origin + length * n30, rj, density, thickness);
    Simulation sim(std::move(p), Walls{}, parameters(beta));
    sim.bond_touching_pairs(1e-9);
    sim.particles().position[1] = origin + (length + stretch) * n30;
    sim.set_time_step(1e-9);
    return sim;
}

} // namespace

TEST(Breakage, CriterionBoundariesE9E10) {
    const BondStrength strength{sigma_c, tau_c};
    // On a unit cross-section the forces are the stresses, and the boundaries are exact.
    const double below = std::nextafter(sigma_c, 0.0);
    EXPECT_EQ(failure_criterion(-sigma_c, 0.0, 1.0, strength), FailureCriterion::tension);
    EXPECT_FALSE(failure_criterion(-below, 0.0, 1.0, strength).has_value());
    EXPECT_EQ(failure_criterion(0.0, tau_c, 1.0, strength), FailureCriterion::shear);
    EXPECT_EQ(failure_criterion(0.0, -tau_c, 1.0, strength), FailureCriterion::shear);
    EXPECT_FALSE(failure_criterion(0.0, std::nextafter(tau_c, 0.0), 1.0, strength).has_value());
    // Compression never breaks.
    EXPECT_FALSE(failure_criterion(1e3 * sigma_c, 0.0, 1.0, strength).has_value());
    // Both exceeded: tension is tested first.
    EXPECT_EQ(failure_criterion(-sigma_c, tau_c, 1.0, strength), FailureCriterion::tension);
    // The forces scale with the cross-section: a bond of area A breaks at sigma_c A.
    const double section = 0.7e-3 * thickness;
    EXPECT_EQ(failure_criterion(-1.001 * sigma_c * section, 0.0, section, strength),
              FailureCriterion::tension);
    EXPECT_FALSE(failure_criterion(-0.999 * sigma_c * section, 0.0, section, strength).has_value());
    EXPECT_EQ(failure_criterion(0.0, 1.001 * tau_c * section, section, strength),
              FailureCriterion::shear);
    EXPECT_FALSE(failure_criterion(0.0, -0.999 * tau_c * section, section, strength).has_value());
}

TEST(Breakage, ModeBoundariesE11) {
    const double s = 10e6;
    EXPECT_EQ(classify_crack(-s, 0.0), CrackMode::tensile);
    EXPECT_EQ(classify_crack(-s, s), CrackMode::tensile);  // |tau/sigma| = 1: tensile
    EXPECT_EQ(classify_crack(-s, -s), CrackMode::tensile); // sign of tau irrelevant
    EXPECT_EQ(classify_crack(-s, std::nextafter(s, 2.0 * s)), CrackMode::shear);
    EXPECT_EQ(classify_crack(-s, -std::nextafter(s, 2.0 * s)), CrackMode::shear);
    EXPECT_EQ(classify_crack(0.0, 0.0), CrackMode::shear); // sigma >= 0 -> shear
    EXPECT_EQ(classify_crack(s, 0.0), CrackMode::shear);
    EXPECT_EQ(classify_crack(s, 1e-3 * s), CrackMode::shear);
}

TEST(Breakage, EnergyE12) {
    // F_n = -47400 N, F_s = 1e5 N: 47400^2 / (2 * 49.5e9) + 1e10 / (2 * 27.225e9)
    // = 0.0226945 + 0.1836547 = 0.2063492 J.
    EXPECT_NEAR(crack_energy(-47400.0, 1e5, kn, ks), 0.2063492, 1e-7);
}

TEST(Breakage, TensileFailureAtSigmaC) {
    {
        Simulation sim = stretched_pair(critical_stretch * (1.0 - 1e-6));
        sim.step();
        EXPECT_TRUE(sim.bonds()[0].intact);
        EXPECT_TRUE(sim.cracks().empty());
    }
    Simulation sim = stretched_pair(critical_stretch * (1.0 + 1e-6));
    const Vec2 xi = sim.particles().position[0], xj = sim.particles().position[1];
    sim.step();
    EXPECT_FALSE(sim.bonds()[0].intact);
    EXPECT_EQ(sim.intact_bond_count(), 0u);
    ASSERT_EQ(sim.cracks().size(), 1u);
    const Crack& c = sim.cracks()[0];
    const double fn = -kn * critical_stretch * (1.0 + 1e-6); // -47400.047 N
    EXPECT_EQ(c.criterion, FailureCriterion::tension);
    EXPECT_EQ(c.mode, CrackMode::tensile); // tau = 0
    EXPECT_NEAR(c.normal_stress, fn / area, 1e-6 * sigma_c);
    EXPECT_NEAR(c.normal_stress, -sigma_c, 2e-6 * sigma_c);
    EXPECT_EQ(c.shear_stress, 0.0);
    EXPECT_NEAR(c.energy, fn * fn / (2.0 * kn), 1e-8 * fn * fn / (2.0 * kn)); // 0.0226946 J
    EXPECT_EQ(c.step, 0);
    EXPECT_EQ(c.time, 0.0);
    EXPECT_EQ(c.particle_i, 0);
    EXPECT_EQ(c.particle_j, 1);
    EXPECT_EQ(c.bond, 0);
    // At r_i / (r_i + r_j) = 1/4 of the way from i to j, length D, perpendicular to the
    // centre line (30 + 90 = 120 degrees). The pair is at rest and the broken bond gives
    // no force, so the positions at failure are those before the step.
    EXPECT_NEAR(c.position.x, xi.x + 0.25 * (xj.x - xi.x), 1e-15);
    EXPECT_NEAR(c.position.y, xi.y + 0.25 * (xj.y - xi.y), 1e-15);
    EXPECT_NEAR(c.length, width, 1e-18);
    EXPECT_NEAR(c.orientation, 2.0 * pi / 3.0, 1e-12);
    // Broken: no force in the failing step, and the stretched pair (now apart) never pulls.
    EXPECT_EQ(sim.particles().force[1], (Vec2{0.0, 0.0}));
    sim.run(10);
    EXPECT_EQ(sim.particles().force[1], (Vec2{0.0, 0.0}));
    EXPECT_EQ(sim.cracks().size(), 1u);
}

TEST(Breakage, DashpotDoesNotCountTowardsFailure) {
    // Spring force just below the limit, and j flying away at 1 m/s with beta = 1: the
    // total normal force is F_n - C_n v_n = -47400 - 54162 N, but E9 uses the spring
    // force only [choice]: intact.
    Simulation sim = stretched_pair(critical_stretch * (1.0 - 1e-6), 1.0);
    sim.particles().velocity[1] = 1.0 * n30;
    sim.step();
    EXPECT_TRUE(sim.bonds()[0].intact);
    // The dashpot did act: on the step's forces in the explicit schemes, in the sweep
    // after them in the pairwise-implicit one (the default): -C_n v+, where the backward
    // Euler velocity v+ = (v + spring kick) / (1 + C_n a) is a few per cent below v.
    const double total = dot(sim.bond_forces()[0].force_on_j, n30);
    EXPECT_LT(total, -47400.0 - 0.95 * 54162.0);
    EXPECT_GT(total, -47400.0 - 54162.0);
}

TEST(Breakage, CompressionNeverBreaks) {
    // Squeezed by 100 times the critical stretch: sigma = +1580 MPa.
    Simulation sim = stretched_pair(-100.0 * critical_stretch);
    sim.step();
    EXPECT_TRUE(sim.bonds()[0].intact);
    EXPECT_NEAR(sim.bonds()[0].normal_force / area, 100.0 * sigma_c, 1e-6 * sigma_c);
}

TEST(Breakage, ShearFailureAtTauC) {
    // At the rest distance (sigma = 0) with the shear spring preloaded (the state is plain
    // data); zero velocities keep F_s through the step.
    for (double sign : {1.0, -1.0}) {
        {
            Simulation sim = stretched_pair(0.0);
            sim.bonds()[0].shear_force = sign * critical_shear * (1.0 - 1e-9);
            sim.step();
            EXPECT_TRUE(sim.bonds()[0].intact);
        }
        Simulation sim = stretched_pair(0.0);
        const double fs = sign * critical_shear * (1.0 + 1e-9);
        sim.bonds()[0].shear_force = fs;
        sim.step();
        EXPECT_FALSE(sim.bonds()[0].intact);
        ASSERT_EQ(sim.cracks().size(), 1u);
        const Crack& c = sim.cracks()[0];
        EXPECT_EQ(c.criterion, FailureCriterion::shear);
        EXPECT_EQ(c.mode, CrackMode::shear); // sigma = 0 -> shear crack
        EXPECT_EQ(c.normal_stress, 0.0);
        EXPECT_NEAR(c.shear_stress, fs / area, 1e-9 * tau_c);
        // E12: 472500^2 / (2 * 27.225e9) = 4.1002 J.
        EXPECT_NEAR(c.energy, fs * fs / (2.0 * ks), 1e-9 * 4.1002);
        EXPECT_NEAR(c.energy, 4.1002, 1e-4);
    }
}

TEST(Breakage, ShearFailureUnderCompressionIsShearCrack) {
    // Compressed by 1e-6 m: F_n = +49500 N (sigma = 16.5 MPa), F_s just above tau_c D t.
    // E12: 49500^2 / (2 k_n) + 472500^2 / (2 k_s) = 0.02475 + 4.10021 J.
    Simulation sim = stretched_pair(-1e-6);
    const double fs = critical_shear * (1.0 + 1e-9);
    sim.bonds()[0].shear_force = fs;
    sim.step();
    ASSERT_EQ(sim.cracks().size(), 1u);
    const Crack& c = sim.cracks()[0];
    EXPECT_EQ(c.criterion, FailureCriterion::shear);
    EXPECT_EQ(c.mode, CrackMode::shear);
    EXPECT_NEAR(c.normal_stress, 49500.0 / area, 1e-6 * 49500.0 / area);
    const double energy = 49500.0 * 49500.0 / (2.0 * kn) + fs * fs / (2.0 * ks);
    EXPECT_NEAR(c.energy, energy, 1e-8 * energy);
    // Broken and compressed: the record is now a frictional contact that pushes,
    // F_n = k_n (r_i + r_j - d) = 49500 N on j along n (no force in the failing step).
    sim.step();
    EXPECT_NEAR(dot(sim.particles().force[1], n30), 49500.0, 1e-3);
}

TEST(Breakage, TensionFailureModeFollowsE11AtTheBoundary) {
    // Tension just past sigma_c (F_n = -47400.05 N) with a shear force below tau_c:
    // |F_s| = 0.999 |F_n| -> |tau/sigma| < 1: tensile crack;
    // |F_s| = 1.001 |F_n| -> |tau/sigma| > 1: shear crack, though the tension criterion
    // fired. Energies by E12 with the two spring forces.
    const double stretch = critical_stretch * (1.0 + 1e-6);
    const double fn = -kn * stretch;
    for (double ratio : {0.999, 1.001}) {
        Simulation sim = stretched_pair(stretch);
        const double fs = ratio * std::abs(fn);
        sim.bonds()[0].shear_force = fs;
        sim.step();
        ASSERT_EQ(sim.cracks().size(), 1u);
        const Crack& c = sim.cracks()[0];
        EXPECT_EQ(c.criterion, FailureCriterion::tension);
        EXPECT_EQ(c.mode, ratio < 1.0 ? CrackMode::tensile : CrackMode::shear);
        const double energy = fn * fn / (2.0 * kn) + fs * fs / (2.0 * ks);
        EXPECT_NEAR(c.energy, energy, 1e-8 * energy);
        EXPECT_NEAR(c.shear_stress, fs / area, 1e-9 * fs / area);
    }
}

TEST(Breakage, CrackSitsAtContactPointOfUnequalPair) {
    // The bigger disk first (index 0 = i, r_i = 3 mm; j has 1 mm), along -y:
    // the crack is r_i/(r_i + r_j) = 3/4 of the way from i to j; the centre line is
    // vertical so the crack is horizontal (orientation 0 mod pi).
    Particles p;
    const Vec2 xi{-1e-3, 5e-3};
    p.add(xi, rj, density, thickness);
    p.add(xi + Vec2{0.0, -length}, ri, density, thickness);
    Simulation sim(std::move(p), Walls{}, parameters(0.0));
    sim.bond_touching_pairs(1e-9);
    const double stretch = 1.5 * critical_stretch;
    sim.particles().position[1].y -= stretch;
    sim.set_time_step(1e-9);
    sim.step();
    ASSERT_EQ(sim.cracks().size(), 1u);
    const Crack& c = sim.cracks()[0];
    EXPECT_NEAR(c.position.x, xi.x, 1e-18);
    EXPECT_NEAR(c.position.y, xi.y - 0.75 * (length + stretch), 1e-15);
    EXPECT_NEAR(c.length, width, 1e-18); // D is symmetric in r_i, r_j
    EXPECT_NEAR(std::min(c.orientation, pi - c.orientation), 0.0, 1e-12); // in [0, pi)
    EXPECT_EQ(c.mode, CrackMode::tensile);
    // E12 at 1.5 times the critical stretch: k_n (1.5 * 9.575758e-7)^2 / 2
    // = 49.5e9 * (1.4363636e-6)^2 / 2 = 0.0510627 J.
    EXPECT_NEAR(c.energy, 0.0510627, 1e-7);
}
