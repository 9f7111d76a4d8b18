// The pressure update on an abstract domain graph (spec section 8: E14, E17, E18 through
// the inventory; the explicit bound; the implicit scheme): one- and two-domain cases
// whose results follow by hand.

#include "../support/domain_graph_builders.hpp"
#include "fluid/jacobi_cg.hpp"
#include "fluid/pressure_solver.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <limits>
#include <stdexcept>
#include <vector>

using namespace hfdem;

namespace {

constexpr double kf = hfdem::test::fluid_bulk_modulus; // K_f, Pa
constexpr double eps = std::numeric_limits<double>::epsilon();

using hfdem::test::Channels;
using hfdem::test::full_start;
using hfdem::test::saturated;
using hfdem::test::with;

const FluidBoundaries sealed{};

} // namespace

TEST(PressureSolver, SchemeNamesRoundTrip) {
    EXPECT_EQ(fluid_scheme_name(FluidScheme::explicit_euler), "explicit");
    EXPECT_EQ(fluid_scheme_name(FluidScheme::implicit_euler), "implicit");
    EXPECT_EQ(parse_fluid_scheme("implicit"), FluidScheme::implicit_euler);
    EXPECT_EQ(parse_fluid_scheme("explicit"), FluidScheme::explicit_euler);
    EXPECT_FALSE(parse_fluid_scheme("rk4").has_value());
    EXPECT_EQ(parse_fluid_linear_solver("cholesky"), FluidLinearSolver::cholesky);
    EXPECT_EQ(parse_fluid_linear_solver("cg"), FluidLinearSolver::conjugate_gradient);
    EXPECT_EQ(PressureSolverOptions{}.scheme, FluidScheme::implicit_euler); // the default
}

TEST(PressureSolver, ExplicitStepMovesTheE14Volume) {
    // V_a = V_b = 1e-6 m^3 at 2 and 1 MPa, C = 1e-16 m^3/(Pa s), dt = 1 ms:
    // q = C dP dt = 1e-16 * 1e6 * 1e-3 = 1e-13 m^3; dP = K_f q / V = 2e9 * 1e-13 / 1e-6 = 200 Pa.
    Channels ch;
    ch.add(0, 1, 1e-16);
    DomainInventory inv = saturated({1e-6, 1e-6}, {2e6, 1e6});
    PressureSolver solver(with(FluidScheme::explicit_euler));
    solver.set_topology(ch.graph(2));
    FluidBalance balance;
    balance.start(inv);
    const FluidStepReport r = solver.step(inv, ch.c, sealed, {}, 1e-3, balance);
    EXPECT_EQ(r.scheme, FluidScheme::explicit_euler);
    EXPECT_NEAR(solver.channel_volumes()[0], 1e-13, 1e-26);
    EXPECT_NEAR(inv.pressure[0], 2e6 - 200.0, 1e-6);
    EXPECT_NEAR(inv.pressure[1], 1e6 + 200.0, 1e-6);
    // The bound: each domain has sum C = 1e-16, V_r / (K_f sum C) = 1e-6 / 2e-7 = 5 s.
    EXPECT_NEAR(r.explicit_stable_dt, 5.0, 1e-12);
}

TEST(PressureSolver, ImplicitStepIsBackwardEulerByHand) {
    // Two equal domains, c = V / K_f = 5e-16 m^3/Pa, g = dt C. Backward Euler:
    //   c (P_a' - P_a) = -g (P_a' - P_b'),  c (P_b' - P_b) = g (P_a' - P_b'),
    // so P_a' + P_b' = P_a + P_b and (P_a' - P_b') = (P_a - P_b) / (1 + 2 g / c).
    // dt = 5 s gives g = c: the difference falls from 1 MPa to 1/3 MPa in one step.
    for (const FluidLinearSolver ls :
         {FluidLinearSolver::conjugate_gradient, FluidLinearSolver::cholesky}) {
        Channels ch;
        ch.add(0, 1, 1e-16);
        DomainInventory inv = saturated({1e-6, 1e-6}, {2e6, 1e6});
        PressureSolver solver(with(FluidScheme::implicit_euler, ls));
        solver.set_topology(ch.graph(2));
        FluidBalance balance;
        balance.start(inv);
        const FluidStepReport r = solver.step(inv, ch.c, sealed, {}, 5.0, balance);
        EXPECT_EQ(r.scheme, FluidScheme::implicit_euler);
        EXPECT_TRUE(r.active_set_converged);
        EXPECT_EQ(r.active_set_iterations, 1);
        EXPECT_NEAR(inv.pressure[0], 1.5e6 + 1e6 / 6.0, 1e-5);
        EXPECT_NEAR(inv.pressure[1], 1.5e6 - 1e6 / 6.0, 1e-5);
        EXPECT_EQ(r.cholesky_factorizations, ls == FluidLinearSolver::cholesky ? 1 : 0);
    }
}

TEST(PressureSolver, StabilityBoundCountsOpenChannelsOfSaturatedDomains) {
    // Domain 0 (V 1e-6) joins 1 (C 1e-16), 2 (C 2e-16), the right side held at 0 Pa
    // (C 3e-16) and the sealed left side (C 1e-10, ignored): sum C = 6e-16, bound
    // 1e-6 / (2e9 * 6e-16) = 0.8333 s. Domain 1 (V 2e-7): sum C = 1e-16 -> 1 s.
    // Domain 2 is unsaturated: no bound of its own.
    Channels ch;
    ch.add(0, 1, 1e-16);
    ch.add(2, 0, 2e-16);
    ch.add(0, reservoir_node(WallSide::right), 3e-16);
    ch.add(reservoir_node(WallSide::left), 0, 1e-10);
    DomainInventory inv;
    inv.initialise(std::vector<double>{1e-6, 2e-7, 1e-9}, full_start(), kf);
    inv.fluid_volume[2] *= 0.5;
    inv.refresh_pressures();
    FluidBoundaries sides{};
    sides[static_cast<int>(WallSide::right)] = {FluidBoundaryKind::fixed_pressure, 0.0};
    const double expected = 1e-6 / (kf * 6e-16);
    EXPECT_NEAR(explicit_stable_time_step(ch.graph(3), inv, ch.c, sides), expected, 1e-12);
    PressureSolver solver;
    solver.set_topology(ch.graph(3));
    FluidBalance balance;
    balance.start(inv);
    EXPECT_NEAR(solver.step(inv, ch.c, sides, {}, 1e-3, balance).explicit_stable_dt, expected,
                1e-12);
    // Nothing saturated with an open channel: no bound.
    Channels none;
    none.add(0, reservoir_node(WallSide::left), 1.0);
    DomainInventory one;
    one.initialise(std::vector<double>{1e-6}, full_start(), kf);
    EXPECT_EQ(explicit_stable_time_step(none.graph(1), one, none.c, sealed),
              std::numeric_limits<double>::infinity());
}

TEST(PressureSolver, FixedPressureSideDrainsAndBooksOutflowPerSide) {
    // One domain at 1 MPa, C = 1e-16 to the right side at 0.2 MPa and 1e-16 to the sealed
    // left side. Explicit, dt = 1 ms: q = 1e-16 * 0.8e6 * 1e-3 = 8e-14 m^3 out to the right.
    Channels ch;
    ch.add(0, reservoir_node(WallSide::right), 1e-16);
    ch.add(reservoir_node(WallSide::left), 0, 1e-16);
    DomainInventory inv = saturated({1e-6}, {1e6});
    FluidBoundaries sides{};
    sides[static_cast<int>(WallSide::right)] = {FluidBoundaryKind::fixed_pressure, 0.2e6};
    PressureSolver solver(with(FluidScheme::explicit_euler));
    solver.set_topology(ch.graph(1));
    FluidBalance balance;
    balance.start(inv);
    solver.step(inv, ch.c, sides, {}, 1e-3, balance);
    const FluidBalanceReport b = evaluate_fluid_balance(balance, inv);
    EXPECT_NEAR(b.outflow[static_cast<int>(WallSide::right)], 8e-14, 1e-27);
    EXPECT_EQ(b.outflow[static_cast<int>(WallSide::left)], 0.0);
    EXPECT_NEAR(inv.pressure[0], 1e6 - kf * 8e-14 / 1e-6, 1e-6);
    // One step moves 3e-5 of the stored volume: the balance closes to the round-off of
    // the stored volume (a few units in its last place), not better.
    EXPECT_LT(std::abs(b.residual), 4.0 * eps * b.stored);
    // A side written as node_a books the same way: inflow from the left at 2 MPa.
    sides[static_cast<int>(WallSide::left)] = {FluidBoundaryKind::fixed_pressure, 2e6};
    solver.step(inv, ch.c, sides, {}, 1e-3, balance);
    EXPECT_GT(solver.channel_volumes()[1], 0.0); // from node_a (the left side) into 0
    const FluidBalanceReport b2 = evaluate_fluid_balance(balance, inv);
    EXPECT_NEAR(b2.outflow[static_cast<int>(WallSide::left)], -solver.channel_volumes()[1], 1e-27);
    EXPECT_LT(std::abs(b2.residual), 4.0 * eps * b2.stored);
}

TEST(PressureSolver, ChannelWithTheSameDomainOnBothSidesCarriesNothing) {
    Channels ch;
    ch.add(0, 0, 1.0);
    ch.add(0, 1, 0.0);
    for (const FluidScheme s : {FluidScheme::explicit_euler, FluidScheme::implicit_euler}) {
        DomainInventory inv = saturated({1e-6, 1e-6}, {1e6, 0.0});
        PressureSolver solver(with(s));
        solver.set_topology(ch.graph(2));
        FluidBalance balance;
        balance.start(inv);
        solver.step(inv, ch.c, sealed, {}, 1.0, balance);
        EXPECT_EQ(solver.channel_volumes()[0], 0.0);
        EXPECT_NEAR(inv.pressure[0], 1e6, 1e-6);
    }
}

TEST(PressureSolver, ImplicitUnsaturatedNeighbourFillsAtZeroPressure) {
    // a saturated at P0 = 1 MPa (c = 5e-16), b unsaturated with room to spare: b stays at
    // P = 0, so (c + g) P_a' = c P0 and b receives g P_a' (g = dt C). dt C = c: P_a' = P0/2.
    Channels ch;
    ch.add(0, 1, 1e-16);
    DomainInventory inv;
    inv.initialise(std::vector<double>{1e-6, 1e-3}, full_start(), kf);
    inv.fill_to_pressure(0, 1e6);
    inv.fluid_volume[1] *= 0.1; // b: V_p = 2e-6 m^3, nine tenths empty
    inv.refresh_pressures();
    const double vf_b = inv.fluid_volume[1];
    PressureSolver solver;
    solver.set_topology(ch.graph(2));
    FluidBalance balance;
    balance.start(inv);
    const FluidStepReport r = solver.step(inv, ch.c, sealed, {}, 5.0, balance);
    EXPECT_TRUE(r.active_set_converged);
    EXPECT_EQ(r.active_set_iterations, 1);
    EXPECT_NEAR(inv.pressure[0], 0.5e6, 1e-5);
    EXPECT_EQ(inv.pressure[1], 0.0);
    EXPECT_NEAR(inv.fluid_volume[1] - vf_b, 5.0 * 1e-16 * 0.5e6, 4.0 * eps * inv.fluid_volume[1]);
}

TEST(PressureSolver, ImplicitSwitchesANeighbourThatFillsWithinTheStep) {
    // As above but b lacks only r = 0.1 c P0 of being full: with b at 0 Pa it would get
    // g P0/2 > r, so it must be saturated at the end. Both saturated, with e_a = c P0,
    // e_b = -r, g = c: P_a + P_b = (e_a + e_b)/c = 0.9 P0, P_a - P_b = (e_a - e_b)/(c + 2g)
    // = 1.1 P0 / 3. So P_a = 0.6333.. P0, P_b = 0.2666.. P0 > 0: consistent.
    const double p0 = 1e6, c = 1e-6 / kf;
    for (const FluidLinearSolver ls :
         {FluidLinearSolver::conjugate_gradient, FluidLinearSolver::cholesky}) {
        Channels ch;
        ch.add(1, 0, 1e-16);
        DomainInventory inv;
        inv.initialise(std::vector<double>{1e-6, 1e-6}, full_start(), kf);
        inv.fill_to_pressure(0, p0);
        inv.fluid_volume[1] -= 0.1 * c * p0;
        inv.refresh_pressures();
        ASSERT_FALSE(inv.saturated(1));
        PressureSolver solver(with(FluidScheme::implicit_euler, ls));
        solver.set_topology(ch.graph(2));
        FluidBalance balance;
        balance.start(inv);
        const FluidStepReport r = solver.step(inv, ch.c, sealed, {}, 5.0, balance);
        EXPECT_TRUE(r.active_set_converged);
        EXPECT_EQ(r.active_set_iterations, 2);
        EXPECT_EQ(r.domains_switched, 1);
        EXPECT_EQ(r.saturated_domains, 2);
        const double sum = 0.9 * p0, diff = 1.1 * p0 / 3.0;
        EXPECT_NEAR(inv.pressure[0], 0.5 * (sum + diff), 1e-4);
        EXPECT_NEAR(inv.pressure[1], 0.5 * (sum - diff), 1e-4);
        EXPECT_LT(evaluate_fluid_balance(balance, inv).relative_error, 1e-12);
    }
}

TEST(PressureSolver, InjectedDomainStaysAtZeroUntilFullThenPressurises) {
    // V_r = 1e-6, phi = 0.002, S_0 = 0.1: room = 0.9 * 2e-9 = 1.8e-9 m^3. Q = 1e-10 m^3/s
    // fills it in t_fill = 18 s; after that P = K_f Q (t - t_fill) / V_r = 200 Pa/s * (t -
    // 18 s). With dt = 0.7 s the fill falls inside step 26 (18.2 s): check every step.
    for (const FluidScheme s : {FluidScheme::explicit_euler, FluidScheme::implicit_euler}) {
        DomainInventory inv;
        inv.initialise(std::vector<double>{1e-6}, InventoryParameters{}, kf);
        Channels ch; // no channels at all
        PressureSolver solver(with(s));
        solver.set_topology(ch.graph(1));
        FluidBalance balance;
        balance.start(inv);
        const Injection injection{0, 1e-10};
        const double dt = 0.7, t_fill = 0.9 * 0.002 * 1e-6 / 1e-10;
        for (int n = 1; n <= 40; ++n) {
            solver.step(inv, ch.c, sealed, injection, dt, balance);
            const double t = n * dt;
            if (t < t_fill) {
                EXPECT_EQ(inv.pressure[0], 0.0) << "step " << n;
                EXPECT_NEAR(inv.saturation(0), 0.1 + 0.9 * t / t_fill, 1e-12);
            } else {
                EXPECT_NEAR(inv.pressure[0], kf * 1e-10 * (t - t_fill) / 1e-6, 1e-6)
                    << "step " << n;
            }
        }
        EXPECT_LT(evaluate_fluid_balance(balance, inv).relative_error, 1e-13);
    }
}

TEST(PressureSolver, CgAndCholeskyGiveTheSameImplicitStep) {
    // A 3 x 4 grid of domains with uneven volumes, conductances and pressures, one side held.
    const int nx = 4, ny = 3, n = nx * ny;
    Channels ch;
    for (int y = 0; y < ny; ++y) {
        for (int x = 0; x < nx; ++x) {
            const int d = y * nx + x;
            if (x + 1 < nx) {
                ch.add(d, d + 1, 1e-16 * (1 + (d % 3)));
            }
            if (y + 1 < ny) {
                ch.add(d, d + nx, 3e-17 * (1 + (d % 5)));
            }
        }
        ch.add(y * nx + nx - 1, reservoir_node(WallSide::right), 2e-16);
    }
    std::vector<double> vr(n), p(n);
    for (int d = 0; d < n; ++d) {
        vr[static_cast<std::size_t>(d)] = 1e-7 * (1.0 + 0.37 * (d % 4));
        p[static_cast<std::size_t>(d)] = 1e5 * (d % 7);
    }
    FluidBoundaries sides{};
    sides[static_cast<int>(WallSide::right)] = {FluidBoundaryKind::fixed_pressure, 1e5};
    std::vector<double> result[2];
    int i = 0;
    for (const FluidLinearSolver ls :
         {FluidLinearSolver::conjugate_gradient, FluidLinearSolver::cholesky}) {
        DomainInventory inv = saturated(vr, p);
        PressureSolver solver(with(FluidScheme::implicit_euler, ls));
        solver.set_topology(ch.graph(n));
        FluidBalance balance;
        balance.start(inv);
        solver.step(inv, ch.c, sides, {3, 1e-12}, 2.0, balance);
        result[i++] = inv.pressure;
    }
    for (int d = 0; d < n; ++d) {
        EXPECT_NEAR(result[0][static_cast<std::size_t>(d)], result[1][static_cast<std::size_t>(d)],
                    1e-6 * 1e6);
    }
}

TEST(PressureSolver, ChannelVolumesAreWhatTheInventoryBooks) {
    // Domain 1 joins 0, 2 and the bottom side; the change of each V_f is the signed sum of
    // its channel volumes (plus the injection), the same numbers at both ends.
    Channels ch;
    ch.add(0, 1, 2e-16);
    ch.add(1, 2, 1e-16);
    ch.add(reservoir_node(WallSide::bottom), 1, 4e-16);
    FluidBoundaries sides{};
    sides[static_cast<int>(WallSide::bottom)] = {FluidBoundaryKind::fixed_pressure, 3e6};
    for (const FluidScheme s : {FluidScheme::explicit_euler, FluidScheme::implicit_euler}) {
        DomainInventory inv = saturated({1e-6, 2e-6, 1e-6}, {1e6, 2e6, 0.5e6});
        const std::vector<double> before = inv.fluid_volume;
        PressureSolver solver(with(s));
        solver.set_topology(ch.graph(3));
        FluidBalance balance;
        balance.start(inv);
        solver.step(inv, ch.c, sides, {2, 1e-11}, 0.5, balance);
        const auto q = solver.channel_volumes();
        // To the round-off of V_f (about 1e-24 m^3 here).
        EXPECT_NEAR(inv.fluid_volume[0] - before[0], -q[0], 4.0 * eps * inv.fluid_volume[0]);
        EXPECT_NEAR(inv.fluid_volume[1] - before[1], q[0] - q[1] + q[2],
                    4.0 * eps * inv.fluid_volume[1]);
        EXPECT_NEAR(inv.fluid_volume[2] - before[2], q[1] + 0.5 * 1e-11,
                    4.0 * eps * inv.fluid_volume[2]);
        EXPECT_DOUBLE_EQ(evaluate_fluid_balance(balance, inv).outflow[2], -q[2]);
    }
}

TEST(PressureSolver, ParallelChannelsAddUp) {
    // Two channels between the same pair (a face pair sharing two edges) act as one of
    // conductance C1 + C2, with the pair written in either order: the matrix entry they
    // share is summed, not overwritten. Backward Euler as above: g = dt (C1 + C2) = c.
    Channels two;
    two.add(0, 1, 0.4e-16);
    two.add(1, 0, 0.6e-16);
    for (const FluidLinearSolver ls :
         {FluidLinearSolver::conjugate_gradient, FluidLinearSolver::cholesky}) {
        for (int pass = 0; pass < 2; ++pass) { // the second pass reuses the written values
            DomainInventory inv = saturated({1e-6, 1e-6}, {2e6, 1e6});
            PressureSolver solver(with(FluidScheme::implicit_euler, ls));
            solver.set_topology(two.graph(2));
            FluidBalance balance;
            balance.start(inv);
            solver.step(inv, two.c, sealed, {}, 5.0, balance);
            if (pass == 1) {
                inv = saturated({1e-6, 1e-6}, {2e6, 1e6});
                solver.step(inv, two.c, sealed, {}, 5.0, balance);
            }
            EXPECT_NEAR(inv.pressure[0], 1.5e6 + 1e6 / 6.0, 1e-5);
            EXPECT_NEAR(inv.pressure[1], 1.5e6 - 1e6 / 6.0, 1e-5);
        }
    }
}

TEST(PressureSolver, TopologyChangeRebuildsThePattern) {
    // The same solver on a two-domain graph, then on a three-domain chain: after
    // set_topology the new pattern (and its Cholesky analysis) is used. Chain of three
    // equal domains at (3, 0, 0) MPa, g = dt C = c: backward Euler is the system
    //   [2 -1 0; -1 3 -1; 0 -1 2] P' = (3, 0, 0) MPa (rows divided by c): det = 8, the
    //   first column of the inverse is (5, 2, 1) / 8, so P' = (15, 6, 3) / 8 MPa (the sum,
    //   3 MPa, is kept: equal volumes, sum V_f conserved).
    for (const FluidLinearSolver ls :
         {FluidLinearSolver::conjugate_gradient, FluidLinearSolver::cholesky}) {
        PressureSolver solver(with(FluidScheme::implicit_euler, ls));
        Channels first;
        first.add(0, 1, 1e-16);
        solver.set_topology(first.graph(2));
        DomainInventory two = saturated({1e-6, 1e-6}, {2e6, 1e6});
        FluidBalance balance;
        balance.start(two);
        solver.step(two, first.c, sealed, {}, 5.0, balance);

        Channels chain;
        chain.add(0, 1, 1e-16);
        chain.add(1, 2, 1e-16);
        solver.set_topology(chain.graph(3));
        EXPECT_EQ(solver.domain_count(), 3);
        EXPECT_EQ(solver.channel_count(), 2u);
        DomainInventory three = saturated({1e-6, 1e-6, 1e-6}, {3e6, 0.0, 0.0});
        balance.start(three);
        solver.step(three, chain.c, sealed, {}, 5.0, balance);
        EXPECT_NEAR(three.pressure[0], 15e6 / 8.0, 1e-5);
        EXPECT_NEAR(three.pressure[1], 6e6 / 8.0, 1e-5);
        EXPECT_NEAR(three.pressure[2], 3e6 / 8.0, 1e-5);
    }
}

TEST(PressureSolver, RejectsBadInput) {
    PressureSolver solver;
    const std::vector<int> a = {reservoir_node(WallSide::left)};
    const std::vector<int> b = {reservoir_node(WallSide::top)};
    EXPECT_THROW(solver.set_topology({1, a, b}), std::invalid_argument); // side to side
    const std::vector<int> far = {5};
    const std::vector<int> zero = {0};
    EXPECT_THROW(solver.set_topology({2, zero, far}), std::invalid_argument);
    const std::vector<int> beyond = {-5};
    EXPECT_THROW(solver.set_topology({2, zero, beyond}), std::invalid_argument);

    const std::vector<int> one = {1};
    solver.set_topology({2, zero, one});
    DomainInventory inv = saturated({1e-6, 1e-6}, {0.0, 0.0});
    FluidBalance balance;
    const std::vector<double> c = {1e-16};
    const std::vector<double> wrong = {1e-16, 1e-16};
    EXPECT_THROW(solver.step(inv, wrong, sealed, {}, 1.0, balance), std::invalid_argument);
    EXPECT_THROW(solver.step(inv, c, sealed, {}, 0.0, balance), std::invalid_argument);
    EXPECT_THROW(solver.step(inv, c, sealed, {2, 1.0}, 1.0, balance), std::invalid_argument);
    DomainInventory three = saturated({1e-6, 1e-6, 1e-6}, {0.0, 0.0, 0.0});
    EXPECT_THROW(solver.step(three, c, sealed, {}, 1.0, balance), std::invalid_argument);
}

TEST(JacobiCg, ActiveRowsGiveTheFullSolveBitForBit) {
    // A chain of 8 unknowns; rows 1, 2, 5 are identity rows with b = 0 and decoupled
    // (zero entries), as the implicit scheme builds them for unsaturated domains.
    const int n = 8;
    const std::vector<bool> active = {true, false, false, true, true, false, true, true};
    std::vector<int> start{0}, row;
    std::vector<double> value;
    std::vector<int> diagonal(n);
    for (int j = 0; j < n; ++j) {
        for (int i = std::max(0, j - 1); i <= std::min(n - 1, j + 1); ++i) {
            const bool coupled =
                active[static_cast<std::size_t>(i)] && active[static_cast<std::size_t>(j)];
            if (i == j)
                diagonal[static_cast<std::size_t>(j)] = static_cast<int>(value.size());
            row.push_back(i);
            value.push_back(i == j ? (active[static_cast<std::size_t>(j)] ? 2.5 + 0.1 * j : 1.0)
                                   : (coupled ? -1.0 : 0.0));
        }
        start.push_back(static_cast<int>(row.size()));
    }
    std::vector<double> b(n, 0.0);
    std::vector<int> rows;
    for (int j = 0; j < n; ++j)
        if (active[static_cast<std::size_t>(j)]) {
            b[static_cast<std::size_t>(j)] = 1.0 + 0.37 * j;
            rows.push_back(j);
        }
    const CscView view{n, start.data(), row.data(), value.data(), diagonal.data()};
    JacobiCgWorkspace full_work, active_work;
    full_work.resize(n);
    active_work.resize(n);
    std::vector<double> x_full(n, 0.0), x_active(n, 0.0);
    const auto full = solve_jacobi_cg(view, b, x_full, full_work, 1e-14, 100);
    const auto part = solve_jacobi_cg(view, b, x_active, active_work, 1e-14, 100, rows);
    EXPECT_TRUE(full.converged);
    EXPECT_EQ(full.iterations, part.iterations);
    for (int j = 0; j < n; ++j)
        EXPECT_EQ(x_full[static_cast<std::size_t>(j)], x_active[static_cast<std::size_t>(j)]) << j;
}
