// PressureSolver::step_wet_region against PressureSolver::step: the same step bit for
// bit (pressures, fluid volumes, channel volumes, the balance, the report) while a front
// advances from an injected domain and a pressurised side into partially saturated
// domains whose volumes change every step, with only the wet region's conductances
// asked for.

#include "../support/domain_graph_builders.hpp"
#include "core/random.hpp"
#include "fluid/pressure_solver.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <gtest/gtest.h>
#include <limits>
#include <vector>

using namespace hfdem;

namespace {

using hfdem::test::Channels;
using hfdem::test::with;

// Hands out conductances from a table; the buffer starts as NaN, so a channel the solver
// did not ask for poisons the result.
class TableSource final : public ChannelConductanceSource {
  public:
    TableSource(const std::vector<double>& truth, std::vector<double>& buffer)
        : truth_(truth), buffer_(buffer) {}
    void evaluate(std::span<const std::int32_t> channels) override {
        for (const std::int32_t k : channels)
            buffer_[static_cast<std::size_t>(k)] = truth_[static_cast<std::size_t>(k)];
        asked += channels.size();
    }
    void evaluate_all() override {
        buffer_ = truth_;
        asked += truth_.size();
        ++all_calls;
    }
    std::size_t asked = 0;
    int all_calls = 0;

  private:
    const std::vector<double>& truth_;
    std::vector<double>& buffer_;
};

bool same_bits(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

// A grid of nx x ny domains: channels to the right and up (some doubled), a self-loop,
// the left column on the left side's reservoir and the right column on the right's.
struct GridCase {
    int nx = 30, ny = 20;
    Channels ch;
    std::vector<double> volume;
    DomainInventory inventory;
    GridCase() {
        Random rng(17);
        const int n = nx * ny;
        for (int y = 0; y < ny; ++y)
            for (int x = 0; x < nx; ++x) {
                const int d = y * nx + x;
                if (x + 1 < nx)
                    ch.add(d, d + 1, 1e-17 * (0.2 + rng.uniform(0.0, 1.0)));
                if (y + 1 < ny)
                    ch.add(d, d + nx, 1e-17 * (0.2 + rng.uniform(0.0, 1.0)));
                if (d % 37 == 0 && x + 1 < nx)
                    ch.add(d + 1, d, 5e-18); // a parallel channel listed the other way
                if (x == 0)
                    ch.add(reservoir_node(WallSide::left), d, 2e-17);
                if (x == nx - 1)
                    ch.add(d, reservoir_node(WallSide::right), 2e-17);
            }
        ch.add(5, 5, 1e-17); // a channel with the same domain on both sides
        volume.resize(static_cast<std::size_t>(n));
        for (auto& v : volume)
            v = 1e-9 * (0.5 + rng.uniform(0.0, 1.0));
        InventoryParameters rule;
        rule.initial_saturation = 0.6;
        rule.porosity = 0.3;
        inventory.initialise(volume, rule, hfdem::test::fluid_bulk_modulus);
        // A few saturated pockets at pressure, one far from everything.
        for (const int d : {10, 11, 40, 299, 577})
            inventory.fill_to_pressure(d, 2e5);
    }
};

struct SolverRun {
    PressureSolver solver;
    DomainInventory inventory;
    FluidBalance balance;
    std::vector<double> conductance;
};

void expect_identical(const SolverRun& a, const SolverRun& b, const FluidStepReport& ra,
                      const FluidStepReport& rb, int step) {
    for (std::size_t d = 0; d < a.inventory.size(); ++d) {
        ASSERT_TRUE(same_bits(a.inventory.fluid_volume[d], b.inventory.fluid_volume[d]))
            << "step " << step << " domain " << d;
        ASSERT_TRUE(same_bits(a.inventory.pressure[d], b.inventory.pressure[d]))
            << "step " << step << " domain " << d;
    }
    const auto qa = a.solver.channel_volumes(), qb = b.solver.channel_volumes();
    for (std::size_t k = 0; k < qa.size(); ++k)
        ASSERT_TRUE(same_bits(qa[k], qb[k]))
            << "step " << step << " channel " << k << ": " << qa[k] << " vs " << qb[k];
    ASSERT_TRUE(same_bits(a.balance.injected.value(), b.balance.injected.value()));
    for (int s = 0; s < 4; ++s)
        ASSERT_TRUE(same_bits(a.balance.outflow[s].value(), b.balance.outflow[s].value()))
            << "side " << s << ": " << a.balance.outflow[s].value() << " vs "
            << b.balance.outflow[s].value();
    ASSERT_EQ(ra.saturated_domains, rb.saturated_domains) << "step " << step;
    ASSERT_EQ(ra.domains_switched, rb.domains_switched) << "step " << step;
    ASSERT_EQ(ra.cg_iterations, rb.cg_iterations) << "step " << step;
    ASSERT_EQ(ra.active_set_iterations, rb.active_set_iterations) << "step " << step;
    ASSERT_EQ(ra.active_set_converged, rb.active_set_converged);
    ASSERT_TRUE(same_bits(ra.explicit_stable_dt, rb.explicit_stable_dt)) << "step " << step;
}

} // namespace

TEST(PressureSolverWetRegion, IsTheFullStepBitForBitAsTheFrontAdvances) {
    const GridCase grid;
    FluidBoundaries sides{};
    sides[static_cast<int>(WallSide::left)] = {FluidBoundaryKind::fixed_pressure, 1e5};
    sides[static_cast<int>(WallSide::right)] = {FluidBoundaryKind::fixed_pressure, 0.0};
    const Injection injection{grid.nx * (grid.ny / 2) + grid.nx / 2, 1e-9};
    const int n = grid.nx * grid.ny;

    SolverRun full{
        PressureSolver(with(FluidScheme::implicit_euler)), grid.inventory, {}, grid.ch.c};
    SolverRun wet{PressureSolver(with(FluidScheme::implicit_euler)),
                  grid.inventory,
                  {},
                  std::vector<double>(grid.ch.c.size(), std::numeric_limits<double>::quiet_NaN())};
    full.solver.set_topology(grid.ch.graph(n));
    wet.solver.set_topology(grid.ch.graph(n));
    full.balance.start(full.inventory);
    wet.balance.start(wet.inventory);
    TableSource source(grid.ch.c, wet.conductance);

    Random rng(5);
    std::vector<double> volume = grid.volume;
    int saturated_at_end = 0, switched = 0, max_iterations = 0;
    for (int step = 0; step < 300; ++step) {
        // The skeleton breathes: every V_r changes a little, some saturated domains
        // expand (and may drain to unsaturated), some compress.
        for (auto& v : volume)
            v *= 1.0 + 2e-4 * (rng.uniform(0.0, 1.0) - 0.5);
        full.inventory.update_apparent_volumes(volume);
        wet.inventory.update_apparent_volumes(volume);
        const FluidStepReport rf = full.solver.step(full.inventory, full.conductance, sides,
                                                    injection, 0.05, full.balance);
        const FluidStepReport rw = wet.solver.step_wet_region(
            wet.inventory, wet.conductance, source, sides, injection, 0.05, wet.balance);
        ASSERT_TRUE(wet.solver.last_step_was_wet_region());
        expect_identical(full, wet, rf, rw, step);
        saturated_at_end = rw.saturated_domains;
        max_iterations = std::max(max_iterations, rw.active_set_iterations);
        switched += rw.domains_switched;
    }
    EXPECT_EQ(source.all_calls, 0);
    // The front moved (domains filled) but the region stayed a part of the graph: the
    // solver asked for fewer conductances than 300 full steps would.
    EXPECT_GT(switched, 50);
    EXPECT_GT(max_iterations, 1); // domains joined within a step
    EXPECT_LT(saturated_at_end, n);
    EXPECT_LT(source.asked, 300 * grid.ch.c.size() / 2);
}

TEST(PressureSolverWetRegion, ExplicitSchemeAndCholeskyTakeTheFullStep) {
    const GridCase grid;
    const FluidBoundaries sealed{};
    const int n = grid.nx * grid.ny;
    for (const PressureSolverOptions options :
         {with(FluidScheme::explicit_euler),
          with(FluidScheme::implicit_euler, FluidLinearSolver::cholesky)}) {
        SolverRun full{PressureSolver(options), grid.inventory, {}, grid.ch.c};
        SolverRun wet{
            PressureSolver(options),
            grid.inventory,
            {},
            std::vector<double>(grid.ch.c.size(), std::numeric_limits<double>::quiet_NaN())};
        full.solver.set_topology(grid.ch.graph(n));
        wet.solver.set_topology(grid.ch.graph(n));
        full.balance.start(full.inventory);
        wet.balance.start(wet.inventory);
        TableSource source(grid.ch.c, wet.conductance);
        for (int step = 0; step < 5; ++step) {
            const FluidStepReport rf = full.solver.step(full.inventory, full.conductance, sealed,
                                                        {40, 1e-13}, 1e-3, full.balance);
            const FluidStepReport rw = wet.solver.step_wet_region(
                wet.inventory, wet.conductance, source, sealed, {40, 1e-13}, 1e-3, wet.balance);
            EXPECT_FALSE(wet.solver.last_step_was_wet_region());
            expect_identical(full, wet, rf, rw, step);
        }
        EXPECT_EQ(source.all_calls, 5);
    }
}

namespace {

// The caller's side of DomainInventorySource: every domain that is not saturated has its
// apparent volume poisoned (NaN: saturated() stays false, anything else read from it
// spreads NaN), and prepare(d) writes the true one back.
class PoisonedVolumes final : public DomainInventorySource {
  public:
    PoisonedVolumes(DomainInventory& inventory, std::vector<double> truth)
        : inventory_(inventory), truth_(std::move(truth)) {}
    void prepare(int d) override {
        inventory_.apparent_volume[static_cast<std::size_t>(d)] =
            truth_[static_cast<std::size_t>(d)];
        prepared.push_back(d);
    }
    void prepare_all() override {
        inventory_.apparent_volume = truth_;
        ++all_calls;
    }
    std::vector<int> prepared;
    int all_calls = 0;

  private:
    DomainInventory& inventory_;
    std::vector<double> truth_;
};

} // namespace

// With a DomainInventorySource the step asks for each domain before it reads anything of
// it but its saturation state: the other domains' apparent volumes may be anything (here
// NaN) and the step is still the full step bit for bit.
TEST(PressureSolverWetRegion, AsksForEachDomainBeforeReadingItsVolume) {
    const GridCase grid;
    FluidBoundaries sides{};
    sides[static_cast<int>(WallSide::left)] = {FluidBoundaryKind::fixed_pressure, 1e5};
    sides[static_cast<int>(WallSide::right)] = {FluidBoundaryKind::fixed_pressure, 0.0};
    const Injection injection{grid.nx * (grid.ny / 2) + grid.nx / 2, 1e-9};
    const int n = grid.nx * grid.ny;
    SolverRun full{
        PressureSolver(with(FluidScheme::implicit_euler)), grid.inventory, {}, grid.ch.c};
    SolverRun wet{PressureSolver(with(FluidScheme::implicit_euler)),
                  grid.inventory,
                  {},
                  std::vector<double>(grid.ch.c.size(), std::numeric_limits<double>::quiet_NaN())};
    full.solver.set_topology(grid.ch.graph(n));
    wet.solver.set_topology(grid.ch.graph(n));
    full.balance.start(full.inventory);
    wet.balance.start(wet.inventory);
    TableSource source(grid.ch.c, wet.conductance);
    Random rng(9);
    std::vector<double> volume = grid.volume;
    std::size_t prepared = 0;
    int switched = 0;
    for (int step = 0; step < 100; ++step) {
        for (auto& v : volume)
            v *= 1.0 + 2e-4 * (rng.uniform(0.0, 1.0) - 0.5);
        full.inventory.update_apparent_volumes(volume);
        wet.inventory.update_apparent_volumes(volume);
        for (std::size_t d = 0; d < volume.size(); ++d)
            if (!wet.inventory.saturated(d))
                wet.inventory.apparent_volume[d] = std::numeric_limits<double>::quiet_NaN();
        PoisonedVolumes volumes(wet.inventory, volume);
        const FluidStepReport rf = full.solver.step(full.inventory, full.conductance, sides,
                                                    injection, 0.05, full.balance);
        const FluidStepReport rw = wet.solver.step_wet_region(
            wet.inventory, wet.conductance, source, sides, injection, 0.05, wet.balance, &volumes);
        ASSERT_TRUE(wet.solver.last_step_was_wet_region());
        expect_identical(full, wet, rf, rw, step);
        EXPECT_EQ(volumes.all_calls, 0);
        // Asked for each touched domain once, and for nothing else.
        std::vector<int> touched(wet.solver.touched_domains().begin(),
                                 wet.solver.touched_domains().end());
        std::sort(touched.begin(), touched.end());
        std::sort(volumes.prepared.begin(), volumes.prepared.end());
        ASSERT_EQ(volumes.prepared, touched) << "step " << step;
        prepared += volumes.prepared.size();
        switched += rw.domains_switched;
        wet.inventory.apparent_volume = volume; // as the caller's next update finds it
    }
    EXPECT_GT(switched, 10);
    EXPECT_LT(prepared, 100u * static_cast<std::size_t>(n) / 2);
}
