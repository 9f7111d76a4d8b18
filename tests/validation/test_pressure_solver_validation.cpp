// The pressure update against analytic solutions and conservation (spec section 8):
// two-domain equalisation, a chain of domains (steady linear profile, slowest mode),
// steady radial flow (logarithmic profile), explicit vs implicit, stability, the
// saturation front, and the global balance of a sealed graph with injection.

#include "../support/domain_graph_builders.hpp"
#include "core/constants.hpp"
#include "fluid/pressure_solver.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <limits>
#include <vector>

using namespace hfdem;

namespace {

constexpr double kf = hfdem::test::fluid_bulk_modulus; // K_f, Pa

using hfdem::test::Channels;
using hfdem::test::full_start;
using hfdem::test::saturated;
using hfdem::test::with;

FluidBoundaries all_sides(FluidBoundaryKind kind, double pressure) {
    FluidBoundaries b{};
    for (auto& side : b) {
        side = {kind, pressure};
    }
    return b;
}

// A chain of n equal domains (V, C) with both ends tied to the left and right sides.
Channels chain(int n, double c) {
    Channels ch;
    ch.add(reservoir_node(WallSide::left), 0, c);
    for (int d = 0; d + 1 < n; ++d) {
        ch.add(d, d + 1, c);
    }
    ch.add(n - 1, reservoir_node(WallSide::right), c);
    return ch;
}

// A deterministic, uneven nx x ny grid graph: volumes, conductances and pressures vary
// from domain to domain; the outer ring of domains joins the nearest side.
struct Grid {
    int nx, ny;
    Channels ch;
    std::vector<double> vr, p;
};
Grid make_grid(int nx, int ny) {
    Grid g{nx, ny, {}, {}, {}};
    const auto id = [nx](int x, int y) { return y * nx + x; };
    for (int y = 0; y < ny; ++y) {
        for (int x = 0; x < nx; ++x) {
            const int d = id(x, y);
            g.vr.push_back(1e-6 * (0.5 + 0.1 * ((d * 7) % 11)));
            g.p.push_back(1e6 * (1.0 + 0.3 * ((d * 5) % 7)));
            if (x + 1 < nx) {
                g.ch.add(d, id(x + 1, y), 1e-15 * (0.3 + 0.2 * ((d * 3) % 5)));
            }
            if (y + 1 < ny) {
                g.ch.add(d, id(x, y + 1), 1e-15 * (0.4 + 0.15 * ((d * 13) % 6)));
            }
            if (x + 1 < nx && y + 1 < ny && (d % 3) == 0) {
                g.ch.add(d, id(x + 1, y + 1), 0.5e-15);
            }
        }
        g.ch.add(reservoir_node(WallSide::left), id(0, y), 1e-15);
        g.ch.add(id(nx - 1, y), reservoir_node(WallSide::right), 1e-15);
    }
    for (int x = 0; x < nx; ++x) {
        g.ch.add(id(x, 0), reservoir_node(WallSide::bottom), 1e-15);
        g.ch.add(reservoir_node(WallSide::top), id(x, ny - 1), 1e-15);
    }
    return g;
}

} // namespace

TEST(PressureSolverValidation, TwoDomainEqualisationFollowsTheExponential) {
    // With P = K_f (V_f - V_p)/V_r: dP_a/dt = -(K_f/V_a) C (P_a - P_b),
    // dP_b/dt = +(K_f/V_b) C (P_a - P_b), so D = P_a - P_b obeys dD/dt = -D/tau with
    // tau = 1 / (K_f C (1/V_a + 1/V_b)), and V_a P_a + V_b P_b is constant (sum V_f is).
    // V_a = 1e-6, V_b = 3e-6, C = 1e-16: tau = 1 / (2e-7 * 4e6/3) = 3.75 s;
    // P_a0 = 5 MPa, P_b0 = 1 MPa -> P_inf = (5 + 3)/4 = 2 MPa.
    const double va = 1e-6, vb = 3e-6, c = 1e-16, pa0 = 5e6, pb0 = 1e6;
    const double tau = 1.0 / (kf * c * (1.0 / va + 1.0 / vb));
    ASSERT_NEAR(tau, 3.75, 1e-12);
    const double p_inf = (va * pa0 + vb * pb0) / (va + vb);
    Channels ch;
    ch.add(0, 1, c);
    for (const FluidScheme s : {FluidScheme::explicit_euler, FluidScheme::implicit_euler}) {
        DomainInventory inv = saturated({va, vb}, {pa0, pb0});
        PressureSolver solver(with(s));
        solver.set_topology(ch.graph(2));
        FluidBalance balance;
        balance.start(inv);
        const double h = 1e-3; // dt / tau
        const double dt = h * tau;
        double max_error = 0.0;
        for (int n = 1; n <= 3000; ++n) {
            solver.step(inv, ch.c, {}, {}, dt, balance);
            const double t = n * dt;
            const double decay = std::exp(-t / tau);
            max_error = std::max({max_error, std::abs(inv.pressure[0] - (p_inf + 3e6 * decay)),
                                  std::abs(inv.pressure[1] - (p_inf - 1e6 * decay))});
            // The discrete solution exactly: D_n = D_0 (1 - h)^n explicit, (1 + h)^-n implicit.
            const double discrete =
                s == FluidScheme::explicit_euler ? std::pow(1.0 - h, n) : std::pow(1.0 + h, -n);
            ASSERT_NEAR((inv.pressure[0] - inv.pressure[1]) / (pa0 - pb0), discrete, 1e-9)
                << fluid_scheme_name(s) << " step " << n;
        }
        // First-order schemes, h = 1e-3: the error of the continuous solution stays below
        // h/2 * max_t (t/tau) e^(-t/tau) * 4 MPa ~ 0.74 kPa.
        EXPECT_LT(max_error, 1e3) << fluid_scheme_name(s);
        EXPECT_NEAR(va * inv.pressure[0] + vb * inv.pressure[1], va * pa0 + vb * pb0,
                    1e-9 * va * pa0);
    }
}

TEST(PressureSolverValidation, ChainSteadyStateIsTheLinearProfile) {
    // The permeameter: n domains in series between the left side at 0.2 MPa and the right
    // side at 0.1 MPa, equal conductances (also to the sides). Steady: the same flow
    // through all n + 1 channels, so P_i = P_L + (P_R - P_L) (i + 1)/(n + 1) and
    // Q = C (P_L - P_R)/(n + 1).
    const int n = 20;
    const double c = 1e-15, pl = 0.2e6, pr = 0.1e6;
    const Channels ch = chain(n, c);
    FluidBoundaries sides{};
    sides[static_cast<int>(WallSide::left)] = {FluidBoundaryKind::fixed_pressure, pl};
    sides[static_cast<int>(WallSide::right)] = {FluidBoundaryKind::fixed_pressure, pr};
    for (const FluidLinearSolver ls :
         {FluidLinearSolver::conjugate_gradient, FluidLinearSolver::cholesky}) {
        DomainInventory inv =
            saturated(std::vector<double>(n, 1e-6), std::vector<double>(n, 0.15e6));
        PressureSolver solver(with(FluidScheme::implicit_euler, ls));
        solver.set_topology(ch.graph(n));
        FluidBalance balance;
        balance.start(inv);
        // The slowest time is V / (K_f C lambda_1), lambda_1 = 4 sin^2(pi / (2 (n+1))):
        // ~22 s. Each step of 100 s shrinks the transient by 1/(1 + 100/22) = 0.18; 30 of
        // them to 1e-22. (Far longer steps reach it at once but move volumes that dwarf V:
        // the pressure read back from the inventory then carries K_f eps q / V of round-off.)
        for (int k = 0; k < 30; ++k) {
            solver.step(inv, ch.c, sides, {}, 100.0, balance);
        }
        for (int i = 0; i < n; ++i) {
            EXPECT_NEAR(inv.pressure[static_cast<std::size_t>(i)],
                        pl + (pr - pl) * (i + 1) / (n + 1), 1e-9 * pl)
                << i;
        }
        const double q = c * (pl - pr) / (n + 1);
        for (std::size_t k = 0; k < ch.c.size(); ++k) {
            EXPECT_NEAR(solver.channel_volumes()[k] / 100.0, q, 1e-8 * q);
        }
    }
}

TEST(PressureSolverValidation, ChainSlowestModeDecaysAtTheDiscreteRate) {
    // Chain of n domains (V, C) between sides held at P_b. The deviation u = P - P_b obeys
    // (V/K_f) du/dt = -C A u, A = tridiag(-1, 2, -1); its slowest eigenvector is
    // u_i = sin(pi (i+1)/(n+1)) with eigenvalue lambda_1 = 4 sin^2(pi / (2 (n+1))). So the
    // mode decays as exp(-alpha t), alpha = K_f C lambda_1 / V; per step exactly by
    // (1 - alpha dt) explicit and 1 / (1 + alpha dt) implicit.
    const int n = 30;
    const double v = 1e-6, c = 1e-16, pb = 1e6, amplitude = 2e6;
    const double lambda1 = 4.0 * std::pow(std::sin(pi / (2.0 * (n + 1))), 2);
    const double alpha = kf * c * lambda1 / v;
    const Channels ch = chain(n, c);
    const FluidBoundaries sides = all_sides(FluidBoundaryKind::fixed_pressure, pb);
    std::vector<double> p0(n), shape(n);
    for (int i = 0; i < n; ++i) {
        shape[static_cast<std::size_t>(i)] = std::sin(pi * (i + 1) / (n + 1));
        p0[static_cast<std::size_t>(i)] = pb + amplitude * shape[static_cast<std::size_t>(i)];
    }
    const double dt = 1e-3 / alpha; // alpha dt = 1e-3; the explicit bound is ~ 1/(4 alpha/lambda1)
    for (const FluidScheme s : {FluidScheme::explicit_euler, FluidScheme::implicit_euler}) {
        DomainInventory inv = saturated(std::vector<double>(n, v), p0);
        PressureSolver solver(with(s));
        solver.set_topology(ch.graph(n));
        FluidBalance balance;
        balance.start(inv);
        const int steps = 2000;
        for (int k = 0; k < steps; ++k) {
            const FluidStepReport r = solver.step(inv, ch.c, sides, {}, dt, balance);
            ASSERT_LT(dt, r.explicit_stable_dt);
        }
        const double per_step =
            s == FluidScheme::explicit_euler ? 1.0 - alpha * dt : 1.0 / (1.0 + alpha * dt);
        const double discrete = std::pow(per_step, steps);
        for (int i = 0; i < n; ++i) {
            const auto u = static_cast<std::size_t>(i);
            EXPECT_NEAR((inv.pressure[u] - pb) / (amplitude * shape[u]), discrete, 1e-8)
                << fluid_scheme_name(s) << " domain " << i;
        }
        // The measured continuous decay rate, -ln(u(t)/u(0))/t, against alpha.
        const double t = steps * dt;
        const double mid = static_cast<double>(n / 2);
        const double measured = -std::log((inv.pressure[n / 2] - pb) /
                                          (amplitude * std::sin(pi * (mid + 1) / (n + 1)))) /
                                t;
        EXPECT_NEAR(measured / alpha, 1.0, 1e-3) << fluid_scheme_name(s);
    }
}

TEST(PressureSolverValidation, RadialSteadyFlowFollowsTheLogProfile) {
    // A uniform medium (permeability k, viscosity mu, thickness t) in polar coordinates:
    // an inner domain (the hole, radius r0) inside nr rings of m sectors at geometric radii
    // up to the drained outer radius R. Two-point conductances exact for radial flow: a
    // sector of angle dtheta between radii r1 < r2 passes Q = k t dtheta dP / (mu ln(r2/r1)),
    // so C_radial = k t dtheta / (mu ln(r2/r1)); tangential links C = k t ln(r+/r-)/(mu dtheta).
    // Injecting Q_in into the hole, the steady pressure is P(r) = P_out + Q_in mu
    // ln(R/r) / (2 pi k t) at every node, whatever the tangential links.
    const int nr = 12, m = 24;
    const double k = 1e-17, mu = 1e-3, t = 1.0, r0 = 0.01, big_r = 0.1, q_in = 1e-9, p_out = 0.1e6;
    const double dtheta = 2.0 * pi / m;
    const double growth = std::pow(big_r / r0, 1.0 / (nr + 1)); // r_i = r0 growth^i
    const auto radius = [&](int ring) { return r0 * std::pow(growth, ring); };
    const auto id = [&](int ring, int sector) { return 1 + (ring - 1) * m + sector; };
    const int n = 1 + nr * m;
    Channels ch;
    std::vector<double> vr(static_cast<std::size_t>(n));
    vr[0] = pi * r0 * r0 * t;
    for (int ring = 1; ring <= nr; ++ring) {
        const double inner = std::sqrt(radius(ring - 1) * radius(ring));
        const double outer = std::sqrt(radius(ring) * radius(ring + 1));
        for (int s = 0; s < m; ++s) {
            vr[static_cast<std::size_t>(id(ring, s))] =
                0.5 * dtheta * (outer * outer - inner * inner) * t;
            const int from = ring == 1 ? 0 : id(ring - 1, s);
            ch.add(from, id(ring, s), k * t * dtheta / (mu * std::log(growth)));
            ch.add(id(ring, s), id(ring, (s + 1) % m),
                   k * t * std::log(outer / inner) / (mu * dtheta) * (1.0 + 0.5 * (s % 3)));
            if (ring == nr) { // to the drained outer radius, on the side the sector faces
                const double angle = (s + 0.5) * dtheta;
                const WallSide side = angle < 0.25 * pi || angle >= 1.75 * pi ? WallSide::right
                                      : angle < 0.75 * pi                     ? WallSide::top
                                      : angle < 1.25 * pi                     ? WallSide::left
                                                                              : WallSide::bottom;
                ch.add(id(ring, s), reservoir_node(side),
                       k * t * dtheta / (mu * std::log(big_r / radius(nr))));
            }
        }
    }
    const FluidBoundaries sides = all_sides(FluidBoundaryKind::fixed_pressure, p_out);
    const auto analytic = [&](double r) {
        return p_out + q_in * mu * std::log(big_r / r) / (2.0 * pi * k * t);
    };
    for (const FluidLinearSolver ls :
         {FluidLinearSolver::conjugate_gradient, FluidLinearSolver::cholesky}) {
        DomainInventory inv =
            saturated(vr, std::vector<double>(static_cast<std::size_t>(n), p_out));
        PressureSolver solver(with(FluidScheme::implicit_euler, ls));
        solver.set_topology(ch.graph(n));
        FluidBalance balance;
        balance.start(inv);
        // The slowest time is below the storage of the disc, pi R^2 t / K_f = 1.6e-11 m^3/Pa,
        // times the resistance from the hole out, mu ln(R/r0) / (2 pi k t) = 3.7e13 Pa s/m^3:
        // ~600 s. Steps of 2000 s shrink the transient by < 1/(1 + 3.4) each; 40 of them.
        for (int step = 0; step < 40; ++step) {
            solver.step(inv, ch.c, sides, {0, q_in}, 2000.0, balance);
        }
        const double dp = analytic(r0) - p_out; // ~ 36.6 kPa
        // CG stops when every row's Jacobi correction is below 1e-13 of max |P|; with dt
        // far beyond the explicit bound that leaves ~1e-8 of dp (Cholesky: round-off).
        const double tolerance = (ls == FluidLinearSolver::cholesky ? 1e-9 : 1e-7) * dp;
        EXPECT_NEAR(inv.pressure[0], analytic(r0), tolerance);
        for (int ring = 1; ring <= nr; ++ring) {
            for (int s = 0; s < m; ++s) {
                EXPECT_NEAR(inv.pressure[static_cast<std::size_t>(id(ring, s))],
                            analytic(radius(ring)), tolerance)
                    << fluid_linear_solver_name(ls) << " ring " << ring << " sector " << s;
            }
        }
        // Steady: the outflow of the last step equals the injection.
        const FluidBalanceReport b = evaluate_fluid_balance(balance, inv);
        EXPECT_LT(b.relative_error, 1e-12);
    }
}

TEST(PressureSolverValidation, ExplicitAndImplicitAgreeWhereExplicitIsStable) {
    // An uneven 10 x 10 grid with two drained sides, an injection and a few partially
    // saturated domains. Both schemes are first order: with dt a fraction of the bound,
    // they differ by O(dt) and halving dt halves the difference.
    Grid g = make_grid(10, 10);
    FluidBoundaries sides{};
    sides[static_cast<int>(WallSide::left)] = {FluidBoundaryKind::fixed_pressure, 0.5e6};
    sides[static_cast<int>(WallSide::top)] = {FluidBoundaryKind::fixed_pressure, 3e6};
    const Injection injection{55, 2e-9};
    const int n = 100;
    const auto run = [&](FluidScheme s, double dt, int steps) {
        DomainInventory inv = saturated(g.vr, g.p);
        for (int d : {12, 47, 48, 81}) { // nearly full, unsaturated: they fill on the way
            inv.fluid_volume[static_cast<std::size_t>(d)] =
                0.9995 * inv.pore_volume(static_cast<std::size_t>(d));
        }
        inv.refresh_pressures();
        PressureSolver solver(with(s));
        solver.set_topology(g.ch.graph(n));
        FluidBalance balance;
        balance.start(inv);
        for (int k = 0; k < steps; ++k) {
            solver.step(inv, g.ch.c, sides, injection, dt, balance);
        }
        return inv.pressure;
    };
    DomainInventory probe = saturated(g.vr, g.p);
    const double bound = explicit_stable_time_step(g.ch.graph(n), probe, g.ch.c, sides);
    const double dt = 0.1 * bound;
    const int steps = 400; // ~ 40 bound times: several local time constants
    const auto diff = [&](double step, int count) {
        const auto pe = run(FluidScheme::explicit_euler, step, count);
        const auto pi_ = run(FluidScheme::implicit_euler, step, count);
        double worst = 0.0;
        for (int d = 0; d < n; ++d) {
            worst = std::max(worst, std::abs(pe[static_cast<std::size_t>(d)] -
                                             pi_[static_cast<std::size_t>(d)]));
        }
        return worst;
    };
    const double d1 = diff(dt, steps);
    const double d2 = diff(dt / 2.0, 2 * steps);
    EXPECT_LT(d1, 0.01 * 3e6); // within 1 % of the pressure range
    EXPECT_GT(d1 / d2, 1.7);   // first order: the difference halves with dt
    EXPECT_LT(d1 / d2, 2.3);
}

TEST(PressureSolverValidation, ImplicitStaysBoundedWhereExplicitDiverges) {
    // A chain between sides at P_b with an uneven initial bump, dt = 100 x the explicit
    // bound. The explicit update overshoots and grows without bound; backward Euler (an
    // M-matrix system) keeps every pressure within [P_b, max P0] and the largest deviation
    // from P_b falls monotonically, step after step.
    const int n = 20;
    const double v = 1e-6, c = 1e-15, pb = 1e6;
    const Channels ch = chain(n, c);
    const FluidBoundaries sides = all_sides(FluidBoundaryKind::fixed_pressure, pb);
    std::vector<double> p0(n);
    for (int i = 0; i < n; ++i) {
        p0[static_cast<std::size_t>(i)] = pb + 1e6 * ((i * 7) % 5) * (i > 3 && i < 15 ? 1.0 : 0.2);
    }
    const double p0_max = *std::max_element(p0.begin(), p0.end());
    DomainInventory probe = saturated(std::vector<double>(n, v), p0);
    const double bound = explicit_stable_time_step(chain(n, c).graph(n), probe, ch.c, sides);
    ASSERT_NEAR(bound, v / (kf * 2.0 * c), 1e-12 * bound);
    const double dt = 100.0 * bound;

    DomainInventory ex = probe;
    PressureSolver explicit_solver(with(FluidScheme::explicit_euler));
    explicit_solver.set_topology(ch.graph(n));
    FluidBalance eb;
    eb.start(ex);
    double explicit_max = 0.0;
    for (int k = 0; k < 10; ++k) {
        explicit_solver.step(ex, ch.c, sides, {}, dt, eb);
    }
    for (double p : ex.pressure) {
        explicit_max = std::max(explicit_max, p);
    }
    EXPECT_GT(explicit_max, 1e6 * p0_max); // diverged

    DomainInventory im = probe;
    PressureSolver implicit_solver(with(FluidScheme::implicit_euler));
    implicit_solver.set_topology(ch.graph(n));
    FluidBalance ib;
    ib.start(im);
    double previous = p0_max - pb;
    for (int k = 0; k < 200; ++k) {
        implicit_solver.step(im, ch.c, sides, {}, dt, ib);
        double deviation = 0.0;
        for (double p : im.pressure) {
            ASSERT_GE(p, pb - 1e-6 * pb);
            ASSERT_LE(p, p0_max + 1e-6 * pb);
            deviation = std::max(deviation, p - pb);
        }
        // Monotone to the round-off of the pressures read back from the inventory.
        ASSERT_LE(deviation, previous + 1e-9 * pb) << "step " << k;
        previous = deviation;
    }
    EXPECT_LT(previous, 1e-3 * (p0_max - pb)); // and it does reach the steady state
}

TEST(PressureSolverValidation, SaturationFrontAdvancesAsTheVolumeBalanceSays) {
    // n partially saturated domains in a sealed chain (S_0 = 0.1, phi = 0.002, V = 1e-6),
    // Q = 1e-10 m^3/s into domain 0. Each domain takes its room phi V (1 - S_0) = 1.8e-9
    // m^3 before it pressurises, and it passes nothing on before then (it is at 0 Pa):
    // domain k saturates at t_k = (k+1) T, T = phi V (1 - S_0) / Q = 18 s, plus the
    // compression storage behind the front. That storage is sum_i V P_i / K_f with
    // P_i <= k Q / C (the k channels carry at most Q): at most (k+1) V k Q / (C K_f).
    const int n = 8;
    const double v = 1e-6, c = 1e-13, q = 1e-10;
    const double room = 0.002 * v * 0.9, period = room / q;
    Channels ch;
    for (int d = 0; d + 1 < n; ++d) {
        ch.add(d, d + 1, c);
    }
    for (const FluidScheme s : {FluidScheme::explicit_euler, FluidScheme::implicit_euler}) {
        DomainInventory inv;
        inv.initialise(std::vector<double>(n, v), InventoryParameters{}, kf);
        const double vf0 = inv.fluid_volume[0];
        PressureSolver solver(with(s));
        solver.set_topology(ch.graph(n));
        FluidBalance balance;
        balance.start(inv);
        // Explicit bound V / (K_f 2 C) = 2.5 ms.
        const double dt = s == FluidScheme::explicit_euler ? 1e-3 : 2e-2;
        std::vector<double> fill_time(n, -1.0);
        double time = 0.0;
        for (int step = 0; fill_time[n - 1] < 0.0; ++step) {
            ASSERT_LT(step, 20'000'000);
            solver.step(inv, ch.c, {}, {0, q}, dt, balance);
            time += dt;
            for (int d = 0; d < n; ++d) {
                const auto u = static_cast<std::size_t>(d);
                if (fill_time[u] < 0.0 && inv.saturated(u)) {
                    fill_time[u] = time;
                }
                // The front is sharp: ahead of the first unsaturated domain nothing moved.
                if (d > 0 && fill_time[u - 1] < 0.0) {
                    ASSERT_EQ(inv.fluid_volume[u], vf0) << "domain " << d;
                }
            }
        }
        for (int k = 0; k < n; ++k) {
            const double expected = (k + 1) * period;
            const double compression = (k + 1) * v * k * q / (c * kf) / q; // as a time
            EXPECT_GE(fill_time[static_cast<std::size_t>(k)], expected - 1e-9)
                << fluid_scheme_name(s) << " domain " << k;
            EXPECT_LE(fill_time[static_cast<std::size_t>(k)], expected + compression + dt)
                << fluid_scheme_name(s) << " domain " << k;
        }
        // Round-off: each step adds to every V_f with an error up to eps V_f, and a
        // constant increment can round the same way every time: |residual| <= steps *
        // eps * sum V_f (here ~1e5 explicit steps: ~1e-11 of the injected volume).
        const FluidBalanceReport b = evaluate_fluid_balance(balance, inv);
        EXPECT_LE(std::abs(b.residual),
                  time / dt * std::numeric_limits<double>::epsilon() * b.stored);
        EXPECT_LT(b.relative_error, 1e-10);
    }
}

TEST(PressureSolverValidation, SealedGraphWithInjectionBalancesToRoundOff) {
    // A sealed 12 x 12 grid (S_0 = 0.1) with injection at its centre and apparent volumes
    // that breathe (+-0.15 % of V_r, more than the pore room at some domains): domains
    // fill, pressurise, desaturate and refill. injected - outflow - change of sum V_f
    // stays at round-off over thousands of steps, with both schemes. A second run drains
    // through two sides and books the outflow.
    Grid g = make_grid(12, 12);
    const int n = 144;
    DomainInventory probe = saturated(g.vr, g.p);
    const double bound = explicit_stable_time_step(
        g.ch.graph(n), probe, g.ch.c, all_sides(FluidBoundaryKind::fixed_pressure, 0.0));
    // The saturated grid's explicit bound is ~0.06 s. 60 s of injection at 6.67e-9 m^3/s:
    // 4e-7 m^3, more than the pore room of the grid (~2.6e-7): everything fills and
    // pressurises (a few MPa), and the breathing of +-0.15 % of V_r swings the pressures
    // by +-3 MPa: domains desaturate and refill.
    const double duration = 60.0, q = 4e-7 / duration;
    for (const bool drained : {false, true}) {
        FluidBoundaries sides{};
        if (drained) {
            sides[static_cast<int>(WallSide::right)] = {FluidBoundaryKind::fixed_pressure, 0.0};
            sides[static_cast<int>(WallSide::top)] = {FluidBoundaryKind::fixed_pressure, 1e5};
        }
        for (const FluidScheme s : {FluidScheme::explicit_euler, FluidScheme::implicit_euler}) {
            DomainInventory inv;
            inv.initialise(g.vr, InventoryParameters{}, kf);
            PressureSolver solver(with(s));
            solver.set_topology(g.ch.graph(n));
            FluidBalance balance;
            balance.start(inv);
            const double dt = s == FluidScheme::explicit_euler ? 0.5 * bound : 2.0 * bound;
            const int steps = static_cast<int>(duration / dt);
            std::vector<double> vr = g.vr;
            std::int64_t switches = 0;
            for (int k = 0; k < steps; ++k) {
                const double phase = 2.0 * pi * k / (steps / 4.0);
                for (int d = 0; d < n; ++d) {
                    const auto u = static_cast<std::size_t>(d);
                    vr[u] = g.vr[u] * (1.0 + 1.5e-3 * std::sin(phase + 0.3 * d));
                }
                inv.update_apparent_volumes(vr);
                const FluidStepReport r = solver.step(inv, g.ch.c, sides, {66, q}, dt, balance);
                ASSERT_TRUE(r.active_set_converged);
                switches += r.domains_switched;
            }
            const FluidBalanceReport b = evaluate_fluid_balance(balance, inv);
            EXPECT_GT(switches, 100) << fluid_scheme_name(s);
            EXPECT_GT(inv.counters.saturated_without_inflow, 0);
            EXPECT_LT(b.relative_error, 1e-12) << fluid_scheme_name(s) << " drained " << drained;
            EXPECT_GT(b.injected, 0.0);
            if (drained) {
                EXPECT_NE(b.outflow[static_cast<int>(WallSide::right)], 0.0);
                EXPECT_NE(b.outflow[static_cast<int>(WallSide::top)], 0.0);
            } else {
                EXPECT_EQ(b.total_outflow, 0.0);
            }
        }
    }
}

TEST(PressureSolverValidation, CgWithFallbackMatchesCholeskyOnAStiffCrack) {
    // A 40 x 40 grid with a crack: a row of channels 1e6 times more conductive, dt = 1e4 x
    // the explicit bound. CG (with its Cholesky fallback) and Cholesky agree.
    Grid g = make_grid(40, 40);
    const int n = 1600;
    for (std::size_t k = 0; k < g.ch.c.size(); ++k) {
        const int a = g.ch.a[k], b = g.ch.b[k];
        if (a >= 0 && b >= 0 && a / 40 == 20 && b == a + 1) {
            g.ch.c[k] *= 1e6;
        }
    }
    FluidBoundaries sides{};
    sides[static_cast<int>(WallSide::right)] = {FluidBoundaryKind::fixed_pressure, 0.0};
    std::vector<double> result[2];
    int i = 0;
    for (const FluidLinearSolver ls :
         {FluidLinearSolver::conjugate_gradient, FluidLinearSolver::cholesky}) {
        DomainInventory inv = saturated(g.vr, g.p);
        PressureSolver solver(with(FluidScheme::implicit_euler, ls));
        solver.set_topology(g.ch.graph(n));
        FluidBalance balance;
        balance.start(inv);
        const double bound = explicit_stable_time_step(g.ch.graph(n), inv, g.ch.c, sides);
        for (int k = 0; k < 5; ++k) {
            solver.step(inv, g.ch.c, sides, {820, 1e-9}, 1e4 * bound, balance);
        }
        EXPECT_LT(evaluate_fluid_balance(balance, inv).relative_error, 1e-12);
        result[i++] = inv.pressure;
    }
    for (int d = 0; d < n; ++d) {
        EXPECT_NEAR(result[0][static_cast<std::size_t>(d)], result[1][static_cast<std::size_t>(d)],
                    1e-6 * 4e6)
            << d;
    }
}
