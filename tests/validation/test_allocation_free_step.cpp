// The time-step loop allocates nothing from the heap in steady state (issue 5): this
// test binary's global operator new counts its calls while a flag is set, and the loop
// of a confined specimen, then of the same specimen with the fluid pumped into the
// borehole, runs under the flag. Neighbour rebuilds and wet-region growth are part of
// the steady state and must reuse their buffers. (Appending to the crack catalogue is
// not: it grows with the run, amortised.)

#include "../support/tiny_cases.hpp"
#include "io/case_config.hpp"
#include "scenarios/specimen_setup.hpp"
#include "simulation/simulation.hpp"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <gtest/gtest.h>
#include <new>

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};

void* counted_allocation(std::size_t size) {
    if (counting.load(std::memory_order_relaxed))
        allocations.fetch_add(1, std::memory_order_relaxed);
    if (void* p = std::malloc(size == 0 ? 1 : size))
        return p;
    throw std::bad_alloc();
}
} // namespace

void* operator new(std::size_t size) {
    return counted_allocation(size);
}
void* operator new[](std::size_t size) {
    return counted_allocation(size);
}
void operator delete(void* p) noexcept {
    std::free(p);
}
void operator delete[](void* p) noexcept {
    std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
    std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
    std::free(p);
}

namespace {

using namespace hfdem;

// 30 x 30 mm, r 0.5-1.0 mm, a 6 mm borehole, model B (the tiny hydrofrac case), with a
// Verlet skin of 1 um so that the confinement's few micrometres rebuild the lists.
const std::string tiny_case = hfdem::test::tiny_hydrofrac_specimen(30.0, 1) + R"([fluid]
zero_load_aperture_m = 5.775e-7
viscosity_pa_s = 1.0e-4
separation_limit_fraction = 0.002
[numerics]
neighbour_skin_fraction = 0.002
)";

// Allocations in `steps` steps (after each stage's own start-up).
long allocations_in(Simulation& sim, std::int64_t steps) {
    allocations = 0;
    counting = true;
    sim.run(steps);
    counting = false;
    return allocations.load();
}

} // namespace

TEST(AllocationFreeStep, ConfinedAndInjectedStepsAllocateNothing) {
    const CaseConfig config = parse_case_text(tiny_case, "tiny.toml");
    Specimen specimen = build_specimen(config, {true, true, true, true});
    Simulation& sim = *specimen.simulation;
    sim.walls()[WallSide::right].control = WallControl::servo;
    sim.walls()[WallSide::right].target_stress = 10e6;
    sim.walls()[WallSide::top].control = WallControl::servo;
    sim.walls()[WallSide::top].target_stress = 5e6;
    // Start-up: the first neighbour builds size the buffers, the parallel regions start.
    sim.run(5000);
    // Then a three times higher confinement: the walls move again, and the lists rebuild.
    sim.walls()[WallSide::right].target_stress = 30e6;
    sim.walls()[WallSide::top].target_stress = 15e6;
    const std::int64_t rebuilds_before = sim.neighbour_rebuilds();
    const long mechanics = allocations_in(sim, 20000);
    const std::int64_t mechanics_rebuilds = sim.neighbour_rebuilds() - rebuilds_before;

    const SpecimenShape& shape = config.packing.shape;
    sim.enable_fluid(fluid_parameters(config), borehole_ring_particles(specimen.packing),
                     shape.width, shape.height);
    sim.fluid().set_injection_rate(2e-4); // m^3/s per metre: a few MPa within the window
    sim.run(200);
    const std::size_t cracks_before = sim.cracks().size();
    const long coupled = allocations_in(sim, 4000);
    std::printf("[measured] allocations: %ld in 20000 confined steps (%lld neighbour "
                "rebuilds), %ld in 4000 steps with the fluid on (borehole at %.2f MPa, "
                "%zu new cracks)\n",
                mechanics, static_cast<long long>(mechanics_rebuilds), coupled,
                sim.fluid().borehole_pressure() / 1e6, sim.cracks().size() - cracks_before);
    EXPECT_GT(mechanics_rebuilds, 0) << "the window should include neighbour rebuilds";
    EXPECT_EQ(mechanics, 0);
    EXPECT_GT(sim.fluid().borehole_pressure(), 1e6);
    EXPECT_EQ(sim.cracks().size(), cracks_before) << "cracks belong to another test";
    EXPECT_EQ(coupled, 0);

    // The same with the flow every 4 steps (multi-rate fluid, docs/fluid-coupling.md), the
    // pumping stopped (the borehole's pressure goes on leaking into the rock), so that no
    // crack forms: the steps between flow steps allocate nothing either.
    FluidParameters multirate = fluid_parameters(config);
    multirate.flow_interval_steps = 4;
    sim.restore(sim.state(), &multirate);
    sim.fluid().set_injection_rate(0.0);
    sim.run(200);
    const std::int64_t flows_before = sim.fluid().statistics().flow_steps;
    const long coupled_multirate = allocations_in(sim, 4000);
    const std::int64_t flows = sim.fluid().statistics().flow_steps - flows_before;
    std::printf("[measured] allocations: %ld in 4000 steps with the flow every 4 steps (%lld "
                "flow steps, borehole at %.2f MPa)\n",
                coupled_multirate, static_cast<long long>(flows),
                sim.fluid().borehole_pressure() / 1e6);
    EXPECT_EQ(sim.cracks().size(), cracks_before) << "cracks belong to another test";
    EXPECT_GE(flows, 1000);
    EXPECT_LT(flows, 4000);
    EXPECT_EQ(coupled_multirate, 0);
}
