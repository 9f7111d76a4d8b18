// Regression of a few coupled steps (mechanics and fluid) of a 30-particle bonded
// cluster: per-particle state and forces and the domain pressures after the steps are in
// tests/regression/data/coupled_cluster.json and must be reproduced exactly, on one
// thread and on two (with every loop split: parallel_min_items = 1).

#include "../validation/mechanics_clusters.hpp"
#include "fluid/fluid_coupling.hpp"
#include "model/walls.hpp"
#include "regression_data.hpp"
#include "simulation/simulation.hpp"

#include <algorithm>
#include <cstdint>
#include <gtest/gtest.h>
#include <omp.h>
#include <vector>

using namespace hfdem;
using namespace hfdem::regression;

namespace {

constexpr std::size_t particle_count = 30;
constexpr std::uint64_t radius_seed = 5;
constexpr std::uint64_t velocity_seed = 6;
constexpr double radius_min = 0.5e-3, radius_max = 1.0e-3; // m
constexpr double min_gap = 0.05e-3;                        // m, between untouching disks
constexpr double speed = 0.05;                             // m/s, random initial velocities
constexpr double density = 2620.0, thickness = 1.0;
constexpr double time_step_fraction = 0.5; // of the stable step
constexpr int steps = 10;
// A wide zero-load aperture and 5 MPa at the left side, so that the domains' pressures
// (and the fluid forces) rise well above round-off within the few steps.
constexpr double zero_load_aperture = 1e-5; // m
constexpr double left_pressure = 5e6;       // Pa

// Restores the OpenMP thread count on scope exit.
class ThreadCount {
  public:
    explicit ThreadCount(int n) : saved_(omp_get_max_threads()) { omp_set_num_threads(n); }
    ~ThreadCount() { omp_set_num_threads(saved_); }
    ThreadCount(const ThreadCount&) = delete;
    ThreadCount& operator=(const ThreadCount&) = delete;

  private:
    int saved_;
};

// The cluster, its inputs and its state after `steps` coupled steps on `threads` threads.
Json run_cluster(int threads) {
    const ThreadCount thread_count(threads);
    std::vector<test::Disk> disks = test::tangent_cluster(
        test::uniform_radii(particle_count, radius_min, radius_max, radius_seed), min_gap);
    // Moved into the outline [0, width] x [0, height], the cluster's bounding box.
    double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
    for (const auto& d : disks) {
        x0 = std::min(x0, d.centre.x - d.radius);
        x1 = std::max(x1, d.centre.x + d.radius);
        y0 = std::min(y0, d.centre.y - d.radius);
        y1 = std::max(y1, d.centre.y + d.radius);
    }
    for (auto& d : disks)
        d.centre -= Vec2{x0, y0};
    const double width = x1 - x0, height = y1 - y0;

    MechanicsParameters mechanics; // Table 1 rock, beta = 1, semi-implicit dashpots
    mechanics.parallel_min_items = 1;
    Simulation sim(test::make_particles(disks, density, thickness), Walls{}, mechanics);
    sim.bond_touching_pairs(1e-9);
    test::randomize_velocities(sim.particles(), speed, velocity_seed);
    test::remove_rigid_motion(sim.particles());
    sim.set_time_step(time_step_fraction * sim.stable_time_step());

    FluidParameters fluid;
    fluid.parallel_min_items = 1;
    fluid.channel.zero_load_aperture = zero_load_aperture;
    fluid.boundaries[static_cast<std::size_t>(WallSide::left)] = {FluidBoundaryKind::fixed_pressure,
                                                                  left_pressure};
    fluid.boundaries[static_cast<std::size_t>(WallSide::right)] = {
        FluidBoundaryKind::fixed_pressure, 0.0};
    fluid.boundaries[static_cast<std::size_t>(WallSide::bottom)] = {FluidBoundaryKind::no_flow,
                                                                    0.0};
    fluid.boundaries[static_cast<std::size_t>(WallSide::top)] = {FluidBoundaryKind::no_flow, 0.0};
    sim.enable_fluid(fluid, {}, width, height);
    sim.fluid().saturate_all();

    const Particles& p = sim.particles();
    Json initial = Json::array();
    for (std::size_t k = 0; k < p.size(); ++k)
        initial.push_back({{"radius", number(p.radius[k])},
                           {"position", vec(p.position[k])},
                           {"velocity", vec(p.velocity[k])},
                           {"spin", number(p.spin[k])}});
    const Json inputs = {
        {"particle_count", particle_count},
        {"radius_range", numbers({radius_min, radius_max})},
        {"seeds", {{"radii", radius_seed}, {"velocities", velocity_seed}}},
        {"density", number(density)},
        {"thickness", number(thickness)},
        {"outline", numbers({width, height})},
        {"time_step", number(sim.time_step())},
        {"steps", steps},
        {"bonds", sim.bonds().size()},
        {"domains", sim.fluid().network().domain_count()},
        {"zero_load_aperture", number(zero_load_aperture)},
        {"sides", "left 5 MPa, right 0 Pa (fixed pressure), bottom and top sealed"},
        {"initial_particles", initial}};

    sim.run(steps);

    const auto fluid_force = sim.fluid().fluid_force();
    const auto fluid_moment = sim.fluid().fluid_moment();
    Json particles = Json::array();
    for (std::size_t k = 0; k < p.size(); ++k)
        particles.push_back({{"position", vec(p.position[k])},
                             {"velocity", vec(p.velocity[k])},
                             {"rotation", number(p.rotation[k])},
                             {"spin", number(p.spin[k])},
                             {"force", vec(p.force[k])},
                             {"moment", number(p.moment[k])},
                             {"fluid_force", vec(fluid_force[k])},
                             {"fluid_moment", number(fluid_moment[k])}});
    Json bonds = Json::array();
    for (const Bond& b : sim.bonds())
        bonds.push_back({{"pair", {b.i, b.j}},
                         {"intact", b.intact},
                         {"normal_force", number(b.normal_force)},
                         {"shear_force", number(b.shear_force)},
                         {"moment", number(b.moment)}});
    const FluidBalanceReport balance = sim.fluid().balance_report();
    const Json outputs = {{"time", number(sim.time())},
                          {"domain_pressures", numbers(sim.fluid().inventory().pressure)},
                          {"fluid_injected", number(balance.injected)},
                          {"fluid_stored_change", number(balance.stored_change)},
                          {"particles", particles},
                          {"bonds", bonds}};
    return {{"description",
             "Ten coupled steps (mechanics and fluid, implicit pressure update) of a bonded "
             "cluster of 30 disks (tests/validation/mechanics_clusters.hpp: tangent_cluster, "
             "r 0.5-1.0 mm, random velocities without rigid motion), every domain saturated "
             "at 0 Pa at the start, 5 MPa at the left side. The state after the steps: "
             "particles (force and moment include the fluid's), bonds, domain pressures. "
             "Deterministic and thread-count independent: compared exactly, on 1 and 2 "
             "threads."},
            {"tolerance", exact()},
            {"inputs", inputs},
            {"outputs", outputs}};
}

} // namespace

TEST(CoupledClusterRegression, TenCoupledStepsOnOneAndTwoThreads) {
    const Json one = run_cluster(1);
    const Json two = run_cluster(2);
    // The run did what it is meant to: the fluid reached the cluster and pushes it.
    const auto& pressures = one["outputs"]["domain_pressures"];
    ASSERT_FALSE(pressures.empty());
    double highest = 0.0;
    for (const auto& x : pressures)
        highest = std::max(highest, x.get<double>());
    EXPECT_GT(highest, 1e4) << "the domain pressures stayed near zero: the case tests little";

    std::vector<std::string> differences;
    collect_differences(one, two, "", Tolerance{}, differences);
    EXPECT_TRUE(differences.empty()) << "1 thread (reference) against 2 threads (value):\n"
                                     << list_differences(differences);
    check_against_reference("coupled_cluster.json", one);
}
