// The fluid coupled into the engine (spec sections 8, 9, 12) on small packed
// specimens: the global fluid balance of coupled runs with injection and through
// topology changes, the explicit and implicit schemes against each other, and the
// steady profile of a small permeameter.

#include "../support/single_thread.hpp"
#include "fluid/fluid_coupling.hpp"
#include "io/case_config.hpp"
#include "scenarios/specimen_setup.hpp"
#include "simulation/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <gtest/gtest.h>
#include <limits>
#include <omp.h>
#include <vector>

using namespace hfdem;

namespace {

std::size_t at(std::int32_t i) {
    return static_cast<std::size_t>(i);
}

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// A bonded specimen of width x height (r 0.5-1.0 mm, seed 1, mass-scaled like the
// tiny test cases), with a borehole when `borehole` > 0, and no walls.
CaseConfig specimen_case(double width, double height, double borehole) {
    CaseConfig config;
    config.packing.shape.width = width;
    config.packing.shape.height = height;
    config.packing.shape.borehole_diameter = borehole;
    config.packing.radius_min = 0.5e-3;
    config.packing.radius_max = 1.0e-3;
    config.packing.seed = 1;
    config.time.density_scaling = 100.0;
    return config;
}

FluidParameters sides(FluidParameters params, FluidBoundary left, FluidBoundary right,
                      FluidBoundary bottom, FluidBoundary top) {
    params.boundaries[static_cast<std::size_t>(WallSide::left)] = left;
    params.boundaries[static_cast<std::size_t>(WallSide::right)] = right;
    params.boundaries[static_cast<std::size_t>(WallSide::bottom)] = bottom;
    params.boundaries[static_cast<std::size_t>(WallSide::top)] = top;
    return params;
}

constexpr FluidBoundary sealed{FluidBoundaryKind::no_flow, 0.0};
FluidBoundary fixed(double pressure) {
    return {FluidBoundaryKind::fixed_pressure, pressure};
}

// The polygon centroid of a domain's outer boundary (its first cycle).
Vec2 domain_centroid(const FlowNetwork& net, std::int32_t d, const std::vector<Vec2>& x) {
    const FlowDomain& domain = net.domains()[at(d)];
    const auto corners = net.cycle_corners(net.cycles()[at(domain.cycle_begin)]);
    const Vec2 origin = x[at(corners[0].particle)];
    double area = 0.0;
    Vec2 sum{};
    for (std::size_t k = 0; k < corners.size(); ++k) {
        const Vec2 a = x[at(corners[k].particle)] - origin;
        const Vec2 b = x[at(corners[(k + 1) % corners.size()].particle)] - origin;
        const double c = cross(a, b);
        area += 0.5 * c;
        sum += (c / 6.0) * (a + b);
    }
    return origin + sum / area;
}

// The floor of the balance's residual (docs/fluid-model.md): every step adds to every
// V_f with a rounding error up to eps V_f, so after N steps |residual| <= N eps sum V_f.
// With K_f = 2 GPa a domain takes in ~1e-3 of its volume per MPa: relative to what was
// injected the floor is ~1e3 N eps, not eps.
double round_off_floor(const FluidBalanceReport& balance, std::int64_t steps) {
    return static_cast<double>(steps) * std::numeric_limits<double>::epsilon() * balance.stored;
}

} // namespace

// A sealed specimen (all four sides no_flow) with a borehole and a constant injection,
// run fully coupled: the fluid balance closes to round-off and the borehole pressure
// rises.
TEST(FluidCouplingValidation, SealedSpecimenWithInjectionBalancesToRoundOff) {
    const test::SingleThread one_thread;
    const auto start = std::chrono::steady_clock::now();
    const CaseConfig config = specimen_case(30e-3, 30e-3, 6e-3);
    Specimen specimen = build_specimen(config, {false, false, false, false});
    Simulation& sim = *specimen.simulation;
    const std::vector<std::int32_t> ring = borehole_ring_particles(specimen.packing);
    ASSERT_FALSE(ring.empty());
    const FluidParameters params = sides(fluid_parameters(config), sealed, sealed, sealed, sealed);
    sim.enable_fluid(params, ring, 30e-3, 30e-3);
    FluidCoupling& fluid = sim.fluid();
    const std::int32_t hole = fluid.borehole_domain();
    ASSERT_GE(hole, 0);
    ASSERT_TRUE(fluid.network().borehole_intact());
    const double cavity = fluid.inventory().pore_volume(at(hole));
    std::vector<Vec2> ring_start;
    Vec2 hole_centre{};
    for (const std::int32_t v : ring) {
        ring_start.push_back(sim.particles().position[at(v)]);
        hole_centre += ring_start.back() / static_cast<double>(ring.size());
    }

    // The rate that would raise a rigid cavity to ~2 MPa over the run: K_f Q T / V_p.
    const int steps = 400;
    const double duration = steps * sim.time_step();
    const double rate = 2e6 * cavity / (fluid.parameters().fluid.bulk_modulus * duration);
    fluid.set_injection_rate(rate);
    std::vector<double> pressure;
    for (int k = 0; k < steps; ++k) {
        sim.step();
        if ((k + 1) % 100 == 0)
            pressure.push_back(fluid.borehole_pressure());
    }
    const FluidBalanceReport balance = fluid.balance_report();
    // The pressure pushes the ring outwards (E19 acts on the particles).
    double outward = 0.0;
    for (std::size_t k = 0; k < ring.size(); ++k) {
        const Vec2 x0 = ring_start[k] - hole_centre;
        outward += dot(sim.particles().position[at(ring[k])] - ring_start[k], x0 / norm(x0));
    }
    outward /= static_cast<double>(ring.size());
    std::printf("{\"test\": \"sealed_injection\", \"particles\": %zu, \"domains\": %d, "
                "\"dt\": %.4g, \"rate\": %.4g, \"injected\": %.6g, \"stored_change\": %.6g, "
                "\"residual\": %.3g, \"floor\": %.3g, \"relative_error\": %.3g, "
                "\"p_hole\": [%.4g, %.4g, %.4g, %.4g], \"ring_outward_m\": %.3g, "
                "\"topology_changes\": %lld, \"seconds\": %.3f}\n",
                sim.particles().size(), fluid.network().domain_count(), sim.time_step(), rate,
                balance.injected, balance.stored_change, balance.residual,
                round_off_floor(balance, steps), balance.relative_error, pressure[0], pressure[1],
                pressure[2], pressure[3], outward,
                static_cast<long long>(fluid.statistics().topology_changes), seconds_since(start));
    EXPECT_GT(outward, 0.0);
    EXPECT_NEAR(balance.injected, rate * duration, 1e-12 * rate * duration);
    EXPECT_LE(std::abs(balance.residual), round_off_floor(balance, steps));
    EXPECT_LT(balance.relative_error, 1e-10);
    for (const double outflow : balance.outflow)
        EXPECT_EQ(outflow, 0.0); // sealed on all sides
    for (std::size_t k = 1; k < pressure.size(); ++k)
        EXPECT_GT(pressure[k], pressure[k - 1]) << "after " << 100 * (k + 1) << " steps";
    // Below the rigid, leak-free cavity's 2 MPa (the hole widens and the rock domains
    // around it take fluid in at 0 Pa until full), but of that order.
    EXPECT_LT(pressure.back(), 2e6);
    EXPECT_GT(pressure.back(), 1e6);
}

namespace {

// The bond joining a and b, or bonds.size().
std::size_t find_bond(const Bonds& bonds, std::int32_t a, std::int32_t b) {
    for (std::size_t k = 0; k < bonds.size(); ++k)
        if ((bonds[k].i == a && bonds[k].j == b) || (bonds[k].i == b && bonds[k].j == a))
            return k;
    return bonds.size();
}

} // namespace

// A topology change through the coupling conserves fluid exactly: a bond of the
// borehole ring breaks and its pair is pulled apart past g_s (the borehole merges with
// the rock domain behind it), then pushed back into contact (the pair adjoins again and
// the borehole is split off again). Between the changes the borehole keeps being
// injected into; the balance closes to round-off throughout.
TEST(FluidCouplingValidation, TopologyChangesThroughTheCouplingConserveFluid) {
    const test::SingleThread one_thread;
    const auto start = std::chrono::steady_clock::now();
    const CaseConfig config = specimen_case(30e-3, 30e-3, 6e-3);
    Specimen specimen = build_specimen(config, {false, false, false, false});
    Simulation& sim = *specimen.simulation;
    const std::vector<std::int32_t> ring = borehole_ring_particles(specimen.packing);
    FluidParameters params = sides(fluid_parameters(config), sealed, sealed, sealed, sealed);
    params.separation_limit = 2e-6; // a small g_s: a small move separates the pair
    sim.enable_fluid(params, ring, 30e-3, 30e-3);
    FluidCoupling& fluid = sim.fluid();
    fluid.saturate_all();
    const std::int32_t domains = fluid.network().domain_count();
    const std::int32_t hole = fluid.borehole_domain();
    const double cavity = fluid.inventory().pore_volume(at(hole));
    const double dt = sim.time_step();
    fluid.set_injection_rate(1e6 * cavity / (fluid.parameters().fluid.bulk_modulus * 200 * dt));
    sim.run(200); // coupled: the borehole at ~1 MPa
    const double p_hole = fluid.borehole_pressure();
    EXPECT_GT(p_hole, 0.3e6);
    ASSERT_EQ(fluid.statistics().topology_changes, 0);
    FluidBalanceReport balance = fluid.balance_report();
    ASSERT_LE(std::abs(balance.residual), round_off_floor(balance, 200));

    // Two neighbours on the ring, bonded.
    const std::int32_t a = ring[0];
    std::int32_t b = -1;
    std::size_t bond = sim.bonds().size();
    for (const std::int32_t c : ring)
        if (c != a && (bond = find_bond(sim.bonds(), a, c)) < sim.bonds().size()) {
            b = c;
            break;
        }
    ASSERT_GE(b, 0);
    std::vector<Vec2>& x = sim.particles().position;
    const Vec2 away = (x[at(a)] - x[at(b)]) / norm(x[at(a)] - x[at(b)]);

    // One fluid-only step across a change: the stored volume grows by exactly the
    // step's injection (sealed: nothing leaves) and the residual moves by no more than
    // one step's rounding (a few eps sum V_f), not by any part of a domain's content.
    const auto across_a_change = [&](const char* what) {
        const FluidBalanceReport before = fluid.balance_report();
        sim.step_fluid_only(dt);
        const FluidBalanceReport after = fluid.balance_report();
        const double injected = fluid.injection_rate() * dt;
        EXPECT_EQ(after.total_outflow, 0.0) << what;
        EXPECT_NEAR(after.stored - before.stored, injected, 1e-9 * injected) << what;
        EXPECT_LE(std::abs(after.residual - before.residual), round_off_floor(after, 4)) << what;
        return std::abs(after.residual - before.residual) / after.stored;
    };

    // Break the bond and pull a away from b by 3 g_s: no longer adjoining.
    sim.break_bond(bond);
    x[at(a)] += (3.0 * params.separation_limit) * away;
    const double jump_merge = across_a_change("merge");
    EXPECT_FALSE(sim.bonds()[bond].adjoining);
    EXPECT_EQ(fluid.statistics().topology_changes, 1);
    EXPECT_EQ(fluid.network().domain_count(), domains - 1);
    EXPECT_GE(fluid.borehole_domain(), 0);
    EXPECT_FALSE(fluid.network().borehole_intact());
    // The borehole's fluid now fills a larger region: its pressure fell.
    const double merged_pressure = fluid.borehole_pressure();
    EXPECT_LT(merged_pressure, p_hole);

    for (int k = 0; k < 50; ++k)
        sim.step_fluid_only(dt);
    EXPECT_EQ(fluid.statistics().topology_changes, 1);

    // Push a back 1e-7 m past where it was bonded: touching, so adjoining again.
    x[at(a)] -= (3.0 * params.separation_limit + 1e-7) * away;
    ASSERT_LT(norm(x[at(a)] - x[at(b)]) - sim.particles().radius[at(a)] -
                  sim.particles().radius[at(b)],
              0.0);
    const double jump_split = across_a_change("split");
    EXPECT_TRUE(sim.bonds()[bond].adjoining);
    EXPECT_EQ(fluid.statistics().topology_changes, 2);
    EXPECT_EQ(fluid.network().domain_count(), domains);
    EXPECT_TRUE(fluid.network().borehole_intact());
    for (int k = 0; k < 50; ++k)
        sim.step_fluid_only(dt);
    balance = fluid.balance_report();
    EXPECT_LE(std::abs(balance.residual), round_off_floor(balance, 302));
    EXPECT_LT(balance.relative_error, 1e-10);
    std::printf("{\"test\": \"topology_change\", \"domains\": %d, \"p_hole\": %.4g, "
                "\"p_merged\": %.4g, \"p_end\": %.4g, \"residual_jump_over_stored\": [%.3g, "
                "%.3g], \"residual\": %.3g, \"floor\": %.3g, \"relative_error\": %.3g, "
                "\"seconds\": %.3f}\n",
                domains, p_hole, merged_pressure, fluid.borehole_pressure(), jump_merge, jump_split,
                balance.residual, round_off_floor(balance, 302), balance.relative_error,
                seconds_since(start));
}

namespace {

// A permeameter (spec section 12): left at P_in, right at P_out, top and bottom sealed,
// every domain saturated at 0 Pa.
struct Permeameter {
    CaseConfig config;
    Specimen specimen;
    double p_in = 0.2e6;
    double p_out = 0.1e6;

    Permeameter(double width, double height, FluidScheme scheme)
        : config(specimen_case(width, height, 0.0)),
          specimen(build_specimen(config, {false, false, false, false})) {
        FluidParameters params =
            sides(fluid_parameters(config), fixed(p_in), fixed(p_out), sealed, sealed);
        params.solver.scheme = scheme;
        sim().enable_fluid(params, {}, width, height);
        sim().fluid().saturate_all();
    }
    Simulation& sim() { return *specimen.simulation; }
};

// The explicit bound of the permeameter's first step (on a copy of its fluid stage).
double first_explicit_bound(Permeameter& m) {
    FluidCoupling probe = m.sim().fluid();
    Bonds bonds = m.sim().bonds();
    Contacts contacts = m.sim().contacts();
    probe.step(m.sim().particles(), bonds, contacts, 1e-15);
    return probe.statistics().last_step.explicit_stable_dt;
}

// The pressure difference of two runs, domain by domain.
std::vector<double> pressure_difference(const FluidCoupling& a, const FluidCoupling& b) {
    std::vector<double> d(a.inventory().size());
    for (std::size_t k = 0; k < d.size(); ++k)
        d[k] = a.inventory().pressure[k] - b.inventory().pressure[k];
    return d;
}

double max_abs(const std::vector<double>& v) {
    double m = 0.0;
    for (const double x : v)
        m = std::max(m, std::abs(x));
    return m;
}

} // namespace

// Where the explicit scheme is stable, the schemes are the forward and backward Euler
// steps of one ODE (the same network, apertures, capacities and sides): after the same
// fluid time T = 40 x the bound their domain pressures differ by O(dt), the
// difference halves with dt, and its extrapolation to dt -> 0 (2 D(dt/2) - D(dt),
// domain by domain) vanishes to O(dt^2): no O(1) discrepancy between the two.
TEST(FluidCouplingValidation, ExplicitAndImplicitAgreeInThePermeameter) {
    const test::SingleThread one_thread;
    const auto start = std::chrono::steady_clock::now();
    Permeameter probe(20e-3, 10e-3, FluidScheme::implicit_euler);
    const double bound = first_explicit_bound(probe);
    ASSERT_GT(bound, 0.0);
    const double range = probe.p_in - probe.p_out;

    const std::vector<double> fractions = {0.2, 0.1, 0.05};
    std::vector<std::vector<double>> difference;
    double largest = 0.0;
    for (const double fraction : fractions) {
        Permeameter a(20e-3, 10e-3, FluidScheme::implicit_euler);
        Permeameter b(20e-3, 10e-3, FluidScheme::explicit_euler);
        ASSERT_EQ(a.sim().fluid().network().domain_count(),
                  b.sim().fluid().network().domain_count());
        const double dt = fraction * bound;
        const auto steps = static_cast<int>(std::lround(40.0 / fraction));
        for (int k = 0; k < steps; ++k) {
            a.sim().step_fluid_only(dt);
            b.sim().step_fluid_only(dt);
        }
        EXPECT_LE(b.sim().fluid().statistics().max_explicit_stable_dt_ratio, 1.0);
        EXPECT_EQ(b.sim().fluid().statistics().last_step.scheme, FluidScheme::explicit_euler);
        EXPECT_EQ(a.sim().fluid().statistics().last_step.scheme, FluidScheme::implicit_euler);
        difference.push_back(pressure_difference(a.sim().fluid(), b.sim().fluid()));
        for (const double p : a.sim().fluid().inventory().pressure)
            largest = std::max(largest, p);
        EXPECT_LT(a.sim().fluid().balance_report().relative_error, 1e-12);
        EXPECT_LT(b.sim().fluid().balance_report().relative_error, 1e-12);
    }
    std::vector<double> extrapolated(difference[0].size());
    for (std::size_t k = 0; k < extrapolated.size(); ++k)
        extrapolated[k] = 2.0 * difference[2][k] - difference[1][k];
    const double d0 = max_abs(difference[0]), d1 = max_abs(difference[1]),
                 d2 = max_abs(difference[2]), e = max_abs(extrapolated);
    std::printf("{\"test\": \"explicit_vs_implicit\", \"domains\": %zu, \"bound\": %.4g, "
                "\"fractions\": [0.2, 0.1, 0.05], \"difference_over_range\": [%.4g, %.4g, "
                "%.4g], \"extrapolated_over_range\": %.3g, \"largest_pressure\": %.6g, "
                "\"ratios\": [%.5f, %.5f], \"seconds\": %.3f}\n",
                difference[0].size(), bound, d0 / range, d1 / range, d2 / range, e / range, largest,
                d1 / d0, d2 / d1, seconds_since(start));
    EXPECT_GT(largest, 0.1e6); // the inlet's pressure has come in
    EXPECT_LT(d0, 5e-3 * range);
    EXPECT_NEAR(d1 / d0, 0.5, 0.01);
    EXPECT_NEAR(d2 / d1, 0.5, 0.01);
    EXPECT_LT(e, 1e-7 * range); // measured 7e-9
}

// The steady state of a small permeameter: the domain pressures fall linearly from
// the inlet to the outlet (Darcy flow in a homogeneous medium), slope
// -(P_in - P_out) / W, and Q_in = Q_out.
TEST(FluidCouplingValidation, PermeameterSteadyProfileIsLinear) {
    const test::SingleThread one_thread;
    const auto start = std::chrono::steady_clock::now();
    const double width = 30e-3, height = 10e-3;
    Permeameter m(width, height, FluidScheme::implicit_euler);
    FluidCoupling& fluid = m.sim().fluid();
    double dt = m.sim().time_step();
    double q_in = 0.0, q_out = 0.0, previous = 0.0;
    int steps = 0;
    for (; steps < 400; ++steps) {
        m.sim().step_fluid_only(dt);
        q_in = fluid.side_inflow_rate()[static_cast<std::size_t>(WallSide::left)];
        q_out = -fluid.side_inflow_rate()[static_cast<std::size_t>(WallSide::right)];
        if (q_in > 0.0 && std::abs(q_in - q_out) < 1e-9 * q_in &&
            std::abs(q_in - previous) < 1e-9 * q_in)
            break;
        previous = q_in;
        dt = std::min(1.2 * dt, 1.0); // steps of up to ~10 slowest time constants
    }
    ASSERT_LT(steps, 400) << "not steady: Q_in " << q_in << ", Q_out " << q_out;

    // Least squares P = a + b x over the domains (centroids of their polygons).
    const FlowNetwork& net = fluid.network();
    const std::vector<Vec2>& x = m.sim().particles().position;
    double sx = 0.0, sp = 0.0, sxx = 0.0, sxp = 0.0, spp = 0.0;
    const auto n = static_cast<double>(net.domain_count());
    for (std::int32_t d = 0; d < net.domain_count(); ++d) {
        const double cx = domain_centroid(net, d, x).x;
        const double p = fluid.inventory().pressure[at(d)];
        sx += cx;
        sp += p;
        sxx += cx * cx;
        sxp += cx * p;
        spp += p * p;
    }
    const double cov = sxp - sx * sp / n, var_x = sxx - sx * sx / n, var_p = spp - sp * sp / n;
    const double slope = cov / var_x;
    const double intercept = (sp - slope * sx) / n;
    const double r2 = cov * cov / (var_x * var_p);
    const double expected = -(m.p_in - m.p_out) / width;
    const double k = 0.5 * (q_in + q_out) * fluid.parameters().fluid.viscosity * width /
                     (height * 1.0 * (m.p_in - m.p_out));
    std::printf("{\"test\": \"permeameter_profile\", \"domains\": %d, \"steps\": %d, "
                "\"q_in\": %.6g, \"q_out\": %.6g, \"k\": %.4g, \"slope\": %.6g, "
                "\"expected_slope\": %.6g, \"slope_ratio\": %.4f, \"p_at_0\": %.6g, "
                "\"p_at_w\": %.6g, \"r2\": %.5f, \"balance\": %.3g, \"seconds\": %.3f}\n",
                net.domain_count(), steps, q_in, q_out, k, slope, expected, slope / expected,
                intercept, intercept + slope * width, r2, fluid.balance_report().relative_error,
                seconds_since(start));
    EXPECT_NEAR(q_out, q_in, 1e-9 * q_in);
    EXPECT_NEAR(slope / expected, 1.0, 0.1); // measured 1.009
    EXPECT_GT(r2, 0.95);                     // measured 0.991
    // The fitted line meets the side pressures at the specimen's edges (measured 4 and
    // 3 % of the drop off: the reservoirs join the edge domains through one channel).
    const double drop = m.p_in - m.p_out;
    EXPECT_NEAR(intercept, m.p_in, 0.1 * drop);
    EXPECT_NEAR(intercept + slope * width, m.p_out, 0.1 * drop);
    // The maximum principle: every domain between the outlet and the inlet pressure.
    for (const double p : fluid.inventory().pressure) {
        EXPECT_GE(p, m.p_out - 1e-6 * drop);
        EXPECT_LE(p, m.p_in + 1e-6 * drop);
    }
    EXPECT_LT(fluid.balance_report().relative_error, 1e-12);
}

// Multi-rate flow (docs/fluid-coupling.md, "Multi-rate flow") against the flow every
// step, fully coupled, in the two flows with an answer: the sealed specimen's borehole
// pumped at a constant rate (a rigid, leak-free cavity would rise by K_f Q t / V_p, 2 MPa
// over the run) and the permeameter's pressure diffusing in from its inlet (towards the
// linear Darcy profile). With the flow every 8 steps the pressures are those of every
// step to within the lag of the interval: the borehole's, compared after flow steps, by
// far less than R (k - 1) dt of the pumping, the permeameter's domains by a small part of
// the drop; the balance closes to round-off in both.
TEST(FluidCouplingValidation, FlowEveryEighthStepMatchesTheFlowEveryStep) {
    const test::SingleThread one_thread;
    const auto start = std::chrono::steady_clock::now();
    constexpr int steps = 400;
    constexpr std::int64_t k = 8;
    const CaseConfig config = specimen_case(30e-3, 30e-3, 6e-3);
    const auto sealed_run = [&](std::int64_t interval) {
        Specimen specimen = build_specimen(config, {false, false, false, false});
        Simulation& sim = *specimen.simulation;
        FluidParameters params = sides(fluid_parameters(config), sealed, sealed, sealed, sealed);
        params.flow_interval_steps = interval;
        sim.enable_fluid(params, borehole_ring_particles(specimen.packing), 30e-3, 30e-3);
        FluidCoupling& fluid = sim.fluid();
        const double cavity = fluid.inventory().pore_volume(at(fluid.borehole_domain()));
        const double duration = steps * sim.time_step();
        fluid.set_injection_rate(2e6 * cavity / (fluid.parameters().fluid.bulk_modulus * duration));
        std::vector<double> pressure; // every 80 steps: after a flow step at either k
        for (int n = 1; n <= steps; ++n) {
            sim.step();
            if (n % 80 == 0)
                pressure.push_back(fluid.borehole_pressure());
        }
        EXPECT_LT(fluid.balance_report().relative_error, 1e-10) << "k " << interval;
        EXPECT_EQ(fluid.statistics().flow_steps, interval == 1 ? steps : steps / interval)
            << "no topology change, no saturation by compression";
        return std::pair{pressure, sim.time_step()};
    };
    const auto [every, dt] = sealed_run(1);
    const auto [eighth, dt8] = sealed_run(k);
    // The pumping rate in pressure: 2 MPa over the run.
    const double rate = 2e6 / (steps * dt);
    double borehole_difference = 0.0;
    for (std::size_t q = 0; q < every.size(); ++q)
        borehole_difference = std::max(borehole_difference, std::abs(eighth[q] - every[q]));

    const auto permeameter_run = [&](std::int64_t interval) {
        Permeameter m(20e-3, 10e-3, FluidScheme::implicit_euler);
        FluidParameters params = m.sim().fluid().parameters();
        params.flow_interval_steps = interval;
        SimulationState state = m.sim().state();
        m.sim().restore(state, &params);
        m.sim().run(steps);
        EXPECT_LT(m.sim().fluid().balance_report().relative_error, 1e-10) << "k " << interval;
        return m.sim().fluid().inventory().pressure;
    };
    const std::vector<double> p1 = permeameter_run(1), p8 = permeameter_run(k);
    ASSERT_EQ(p1.size(), p8.size());
    double largest = 0.0, domain_difference = 0.0;
    for (std::size_t d = 0; d < p1.size(); ++d) {
        largest = std::max(largest, p1[d]);
        domain_difference = std::max(domain_difference, std::abs(p8[d] - p1[d]));
    }
    const double drop = 0.2e6 - 0.1e6;
    std::printf("{\"test\": \"multirate_vs_every_step\", \"k\": %lld, \"dt\": %.4g, "
                "\"p_hole\": [%.7g, %.7g, %.7g, %.7g, %.7g], \"p_hole_k\": [%.7g, %.7g, %.7g, "
                "%.7g, %.7g], \"hole_difference_pa\": %.4g, \"lag_bound_pa\": %.4g, "
                "\"permeameter_largest_pa\": %.6g, \"permeameter_difference_over_drop\": "
                "%.3g, \"seconds\": %.3f}\n",
                static_cast<long long>(k), dt, every[0], every[1], every[2], every[3], every[4],
                eighth[0], eighth[1], eighth[2], eighth[3], eighth[4], borehole_difference,
                rate * static_cast<double>(k - 1) * dt, largest, domain_difference / drop,
                seconds_since(start));
    EXPECT_EQ(dt, dt8);
    EXPECT_GT(every.back(), 1e6); // pumped up, as SealedSpecimenWithInjection...
    // Measured 740 Pa of 1.35 MPa (k = 8, 30 x 30 mm), against a lag bound of 35 kPa.
    EXPECT_LT(borehole_difference, 0.1 * rate * static_cast<double>(k - 1) * dt);
    // The domains start at 0 Pa: the front from the inlet has come in (measured 21 kPa in
    // the domain next to it after 400 steps), the multi-rate one within 0.2 % of the drop.
    EXPECT_GT(largest, 0.1 * drop);
    EXPECT_LT(domain_difference, 1e-2 * drop);
}

// The coupled step gives the same bits on 1 and 2 threads: every fluid loop is per
// record, per channel or per particle with a fixed order of sums (the serial-loop
// threshold set to 1, so that even this small system really is split).
TEST(FluidCouplingValidation, OneAndTwoThreadsGiveTheSameBits) {
    CaseConfig config = specimen_case(30e-3, 30e-3, 6e-3);
    config.numerics.parallel_min_items = 1;
    const auto run = [&](int threads) {
        const int saved = omp_get_max_threads();
        omp_set_num_threads(threads);
        Specimen specimen = build_specimen(config, {false, false, false, false});
        Simulation& sim = *specimen.simulation;
        FluidParameters params =
            sides(fluid_parameters(config), fixed(0.0), fixed(0.0), sealed, fixed(0.5e6));
        sim.enable_fluid(params, borehole_ring_particles(specimen.packing), 30e-3, 30e-3);
        sim.fluid().set_injection_rate(1e-4);
        sim.run(300);
        omp_set_num_threads(saved);
        return sim.state();
    };
    const SimulationState one = run(1), two = run(2);
    ASSERT_EQ(one.particles.size(), two.particles.size());
    for (std::size_t p = 0; p < one.particles.size(); ++p) {
        EXPECT_EQ(one.particles.position[p], two.particles.position[p]) << p;
        EXPECT_EQ(one.particles.force[p], two.particles.force[p]) << p;
    }
    EXPECT_EQ(one.fluid.inventory.fluid_volume, two.fluid.inventory.fluid_volume);
    EXPECT_EQ(one.fluid.inventory.pressure, two.fluid.inventory.pressure);
    EXPECT_GT(
        *std::max_element(one.fluid.inventory.pressure.begin(), one.fluid.inventory.pressure.end()),
        0.0);
}
