// The numerical health check on a 3 x 3 bonded square of equal disks between two
// platens: the healthy state passes, and each injected fault is named with its id.
#include "core/constants.hpp"
#include "simulation/numerical_guard.hpp"

#include <gtest/gtest.h>
#include <limits>
#include <memory>
#include <string>

using namespace hfdem;

namespace {

constexpr double radius = 0.5e-3; // m
constexpr double density = 2620.0;
constexpr double thickness = 1.0;
constexpr double not_a_number = std::numeric_limits<double>::quiet_NaN();

// Particles 0..8 row by row from the bottom left, centres 2r apart (touching), the
// bottom and top walls tangent to the bottom and top rows.
// The dashpot scheme is the default unless a test needs the explicit one.
std::unique_ptr<Simulation> square_cluster(DashpotScheme scheme = DampingParameters{}.scheme) {
    Particles particles;
    for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 3; ++col)
            particles.add({2.0 * radius * col, 2.0 * radius * row}, radius, density, thickness);
    Walls walls;
    walls[WallSide::bottom].active = true;
    walls[WallSide::bottom].position = -radius;
    walls[WallSide::top].active = true;
    walls[WallSide::top].position = 5.0 * radius;
    walls[WallSide::left].position = -radius; // inactive: never checked
    walls[WallSide::right].position = 5.0 * radius;
    MechanicsParameters parameters;
    parameters.damping.scheme = scheme;
    auto sim = std::make_unique<Simulation>(std::move(particles), walls, parameters);
    sim->bond_touching_pairs(1e-9);
    sim->set_time_step(0.5 * sim->stable_time_step());
    return sim;
}

bool contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

} // namespace

TEST(NumericalGuard, HealthyClusterPasses) {
    auto sim = square_cluster();
    ASSERT_EQ(sim->bonds().size(), 12u);          // 6 horizontal + 6 vertical neighbours
    sim->particles().velocity[4] = {0.01, -0.02}; // some motion to check
    sim->run(200);
    const auto diagnosis = check_numerical_health(*sim, platen_health_limits(*sim));
    EXPECT_FALSE(diagnosis) << diagnosis->message();
}

TEST(NumericalGuard, PlatenLimitsFollowTheStrainEnergyAtStrength) {
    auto sim = square_cluster();
    const RockMaterial rock; // the defaults MechanicsParameters holds
    const double area = 9.0 * pi * radius * radius;
    const double strength = rock.shear_strength; // 157.5 MPa > sigma_c = 15.8 MPa
    const double strain_energy =
        strength * strength / (2.0 * rock.young_modulus) * area * rock.thickness;
    const HealthLimits limits = platen_health_limits(*sim);
    EXPECT_DOUBLE_EQ(limits.max_kinetic_energy, 2.0 * strain_energy); // the factor 2
    EXPECT_DOUBLE_EQ(limits.escape_distance, 2.0 * radius);
}

TEST(NumericalGuard, NanVelocityIsNamedWithItsParticle) {
    auto sim = square_cluster();
    sim->run(10);
    sim->particles().velocity[4].y = not_a_number;
    const auto d = check_numerical_health(*sim, platen_health_limits(*sim));
    ASSERT_TRUE(d);
    EXPECT_EQ(d->what, "non-finite velocity");
    EXPECT_TRUE(contains(d->where, "particle 4 at (1, 1) mm, step 10")) << d->where;
    EXPECT_TRUE(contains(d->likely_cause, "time step")) << d->likely_cause;
    EXPECT_TRUE(contains(d->message(), d->what + " at " + d->where)) << d->message();
}

TEST(NumericalGuard, NanSpreadsAndTheCountIsGiven) {
    // The explicit scheme, where a NaN moves one bond per step (the pairwise-implicit
    // sweep carries it through the whole cluster within the step).
    auto sim = square_cluster(DashpotScheme::lagged);
    sim->particles().velocity[4].x = not_a_number;
    sim->step(); // 4's bonds give non-finite forces to 1, 3, 5 and 7
    const auto d = check_numerical_health(*sim, platen_health_limits(*sim));
    ASSERT_TRUE(d);
    EXPECT_EQ(d->what, "non-finite force");
    EXPECT_TRUE(contains(d->where, "particle 1 ")) << d->where;
    EXPECT_TRUE(contains(d->where, "(5 particles affected)")) << d->where;
}

TEST(NumericalGuard, NanBondForceIsNamedWithItsBond) {
    auto sim = square_cluster();
    sim->run(5);
    sim->bonds()[7].shear_force = not_a_number;
    const Bond& b = sim->bonds()[7];
    const auto d = check_numerical_health(*sim, platen_health_limits(*sim));
    ASSERT_TRUE(d);
    EXPECT_EQ(d->what, "non-finite bond force");
    EXPECT_TRUE(contains(d->where, "bond 7 between particles " + std::to_string(b.i) + " and " +
                                       std::to_string(b.j)))
        << d->where;
}

TEST(NumericalGuard, HugeVelocityIsRunawayKineticEnergy) {
    auto sim = square_cluster();
    // 1e4 m/s: 0.5 m v^2 = 1e5 J for m = rho pi r^2 t = 2.06e-3 kg, far above the
    // limit of about 2.7 J.
    sim->particles().velocity[2] = {1e4, 0.0};
    const HealthLimits limits = platen_health_limits(*sim);
    const double mass = density * pi * radius * radius * thickness;
    ASSERT_GT(0.5 * mass * 1e8, limits.max_kinetic_energy);
    const auto d = check_numerical_health(*sim, limits);
    ASSERT_TRUE(d);
    EXPECT_EQ(d->what, "runaway kinetic energy");
    EXPECT_TRUE(contains(d->where, "particle 2 at (2, 0) mm")) << d->where;
    EXPECT_TRUE(contains(d->where, "1e+04 m/s")) << d->where;
}

TEST(NumericalGuard, ParticleBeyondAnActiveWallHasEscaped) {
    auto sim = square_cluster();
    const HealthLimits limits = platen_health_limits(*sim); // 2 r = 1 mm
    // Centre 0.9 mm above the top wall (at 2.5 mm): inside the limit.
    sim->particles().position[7] = {1e-3, 3.4e-3};
    EXPECT_FALSE(check_numerical_health(*sim, limits));
    // 1.5 mm above it: escaped.
    sim->particles().position[7] = {1e-3, 4.0e-3};
    const auto d = check_numerical_health(*sim, limits);
    ASSERT_TRUE(d);
    EXPECT_EQ(d->what, "particle escaped through the top wall");
    EXPECT_TRUE(contains(d->where, "particle 7 at (1, 4) mm")) << d->where;
    EXPECT_TRUE(contains(d->where, "1.5 mm beyond the wall at 2.5 mm")) << d->where;
}

TEST(NumericalGuard, InactiveWallsAreNotChecked) {
    auto sim = square_cluster();
    sim->particles().position[3] = {-10e-3, 2e-3}; // 9.5 mm left of the inactive left wall
    EXPECT_FALSE(check_numerical_health(*sim, platen_health_limits(*sim)));
}

TEST(NumericalGuard, CauseComparesTheTimeStepWithTheStableStep) {
    auto sim = square_cluster();
    const double stable = sim->stable_time_step_estimate();
    ASSERT_GT(stable, 0.0);
    sim->set_time_step(4.0 * stable);
    sim->particles().spin[0] = not_a_number;
    const auto d = check_numerical_health(*sim, platen_health_limits(*sim));
    ASSERT_TRUE(d);
    EXPECT_EQ(d->what, "non-finite spin");
    EXPECT_TRUE(contains(d->likely_cause, "is too large for the stiffness and damping"))
        << d->likely_cause;
    EXPECT_TRUE(contains(d->likely_cause, "(4 x too large)")) << d->likely_cause;
    EXPECT_TRUE(contains(d->likely_cause, "time.time_step_s")) << d->likely_cause;
}

TEST(NumericalGuard, NamesANonFiniteFluidDomain) {
    // The 3 x 3 square has four square domains; the fluid is switched on and one
    // domain's pressure is then corrupted through a state round trip.
    auto sim = square_cluster();
    FluidParameters fluid;
    fluid.separation_limit = 0.25 * radius;
    sim->enable_fluid(fluid, {}, 6.0 * radius, 6.0 * radius);
    ASSERT_EQ(sim->fluid().network().domain_count(), 4);
    sim->run(10);
    EXPECT_FALSE(check_numerical_health(*sim, platen_health_limits(*sim)));
    SimulationState state = sim->state();
    state.fluid.inventory.pressure[2] = not_a_number;
    sim->restore(state, &fluid);
    const auto diagnosis = check_numerical_health(*sim, platen_health_limits(*sim));
    ASSERT_TRUE(diagnosis);
    EXPECT_EQ(diagnosis->what, "non-finite fluid state");
    EXPECT_TRUE(contains(diagnosis->where, "domain 2")) << diagnosis->where;
}
