// Cost of one fluid pressure step on a 20,000-domain graph (spec section 8), for the
// explicit scheme and the implicit scheme with each linear solver. The graph: a 100 x 200
// grid of domains (4 neighbours each, the outer ring tied to the sides, left and right
// drained at 0.1 MPa), V_r = (0.5..1.5) x 1e-7 m^3 (the polygon of a few 0.7 mm
// particles), every channel at the aperture w0/2 of a contact loaded to F0 (model B,
// w0 = 5.775e-7 m, mu = 0.1 mPa s, L_p = 1.4 mm), the mechanical step dt = 5e-9 s.
// Cases: "intact" (saturated at 1-10 MPa), "crack" (as intact plus a 150-channel crack
// opened to 50 um: dt is then ~15 x the explicit bound), "partial" (S_0 = 0.1 except a
// saturated disc of 2,000 domains around the injection). Prints one JSON line per case:
//   {"benchmark": "fluid-step", "case": ..., "scheme": ..., "solver": ..., "domains": N,
//    "channels": M, "steps": S, "us_per_step": X, "cg_iterations_per_step": ...,
//    "cholesky_per_step": ..., "allocations_per_step": ..., "explicit_bound_s": ...}
// Usage: bench_fluid_solver [steps] [case]   (case: intact, crack or partial; default all)
#include "fluid/channel_law.hpp"
#include "fluid/pressure_solver.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace {
std::atomic<long> allocations{0};
}

void* operator new(std::size_t size) {
    allocations.fetch_add(1, std::memory_order_relaxed);
    if (void* p = std::malloc(size == 0 ? 1 : size)) {
        return p;
    }
    throw std::bad_alloc();
}
// The replaced operator new allocates with malloc, so free is the matching release; g++
// cannot see that through the replacement and warns.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept {
    std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
    std::free(p);
}
#pragma GCC diagnostic pop

using namespace hfdem;

namespace {

struct Graph {
    int n = 0;
    std::vector<int> a, b;
    std::vector<double> c, vr, p0;
};

Graph make_graph(int nx, int ny, bool crack) {
    Graph g;
    g.n = nx * ny;
    const auto id = [nx](int x, int y) { return y * nx + x; };
    const double w0 = 5.775e-7, mu = 1e-4, lp = 1.4e-3;
    const double c_intact = channel_conductance(w0 / 2.0, lp, 1.0, mu);
    const double c_crack = channel_conductance(50e-6, lp, 1.0, mu);
    unsigned state = 12345u;
    const auto uniform = [&state]() {
        state = state * 1664525u + 1013904223u;
        return (state >> 8) / 16777216.0;
    };
    for (int y = 0; y < ny; ++y) {
        for (int x = 0; x < nx; ++x) {
            const int d = id(x, y);
            g.vr.push_back(1e-7 * (0.5 + uniform()));
            g.p0.push_back(1e6 * (1.0 + 9.0 * uniform()));
            if (x + 1 < nx) {
                g.a.push_back(d);
                g.b.push_back(id(x + 1, y));
                const bool in_crack = crack && y == ny / 2 && x >= nx / 2 - 75 && x < nx / 2 + 75;
                g.c.push_back(in_crack ? c_crack : c_intact * (0.5 + uniform()));
            }
            if (y + 1 < ny) {
                g.a.push_back(d);
                g.b.push_back(id(x, y + 1));
                g.c.push_back(c_intact * (0.5 + uniform()));
            }
        }
        g.a.push_back(reservoir_node(WallSide::left));
        g.b.push_back(id(0, y));
        g.c.push_back(c_intact);
        g.a.push_back(id(nx - 1, y));
        g.b.push_back(reservoir_node(WallSide::right));
        g.c.push_back(c_intact);
    }
    for (int x = 0; x < nx; ++x) {
        g.a.push_back(id(x, 0));
        g.b.push_back(reservoir_node(WallSide::bottom));
        g.c.push_back(c_intact);
        g.a.push_back(reservoir_node(WallSide::top));
        g.b.push_back(id(x, ny - 1));
        g.c.push_back(c_intact);
    }
    return g;
}

} // namespace

int main(int argc, char** argv) {
    const int steps = argc > 1 ? std::atoi(argv[1]) : 200;
    const std::string only = argc > 2 ? argv[2] : "";
    const int nx = 200, ny = 100;
    const double dt = 5e-9, kf = 2e9;
    FluidBoundaries sides{};
    sides[static_cast<int>(WallSide::left)] = {FluidBoundaryKind::fixed_pressure, 0.1e6};
    sides[static_cast<int>(WallSide::right)] = {FluidBoundaryKind::fixed_pressure, 0.1e6};
    struct Run {
        const char* name;
        FluidScheme scheme;
        FluidLinearSolver solver;
    };
    const Run runs[] = {
        {"explicit", FluidScheme::explicit_euler, FluidLinearSolver::cholesky},
        {"implicit", FluidScheme::implicit_euler, FluidLinearSolver::conjugate_gradient},
        {"implicit", FluidScheme::implicit_euler, FluidLinearSolver::cholesky}};
    for (const std::string kase : {"intact", "crack", "partial"}) {
        if (!only.empty() && only != kase) {
            continue;
        }
        const Graph g = make_graph(nx, ny, kase == "crack");
        const int injection_domain = (ny / 2) * nx + nx / 2;
        for (const Run& run : runs) {
            DomainInventory inv;
            InventoryParameters params;
            params.initial_saturation = kase == "partial" ? 0.1 : 1.0;
            inv.initialise(g.vr, params, kf);
            for (int d = 0; d < g.n; ++d) {
                const int x = d % nx - nx / 2, y = d / nx - ny / 2;
                if (kase != "partial" || x * x + y * y < 640) {
                    inv.fill_to_pressure(d, g.p0[static_cast<std::size_t>(d)]);
                }
            }
            PressureSolverOptions options;
            options.scheme = run.scheme;
            options.linear_solver = run.solver;
            PressureSolver solver(options);
            solver.set_topology({g.n, g.a, g.b});
            FluidBalance balance;
            balance.start(inv);
            const Injection injection{injection_domain, 1e-6};
            // Warm-up (first factorisation, caches).
            FluidStepReport first = solver.step(inv, g.c, sides, injection, dt, balance);
            std::vector<double> vr = g.vr;
            long cg = 0, chol = 0;
            std::vector<double> seconds;
            seconds.reserve(static_cast<std::size_t>(steps));
            const long alloc_before = allocations.load();
            for (int k = 0; k < steps; ++k) {
                const auto start = std::chrono::steady_clock::now();
                inv.update_apparent_volumes(vr);
                const FluidStepReport r = solver.step(inv, g.c, sides, injection, dt, balance);
                seconds.push_back(
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
                        .count());
                cg += r.cg_iterations;
                chol += r.cholesky_factorizations;
            }
            const long alloc = allocations.load() - alloc_before;
            std::sort(seconds.begin(), seconds.end());
            nlohmann::ordered_json line;
            line["benchmark"] = "fluid-step";
            line["case"] = kase;
            line["scheme"] = run.name;
            line["solver"] = run.scheme == FluidScheme::explicit_euler
                                 ? "none"
                                 : std::string(fluid_linear_solver_name(run.solver));
            line["domains"] = g.n;
            line["channels"] = g.a.size();
            line["steps"] = steps;
            line["us_per_step_median"] = 1e6 * seconds[seconds.size() / 2];
            line["us_per_step_min"] = 1e6 * seconds.front();
            line["cg_iterations_per_step"] = static_cast<double>(cg) / steps;
            line["cholesky_per_step"] = static_cast<double>(chol) / steps;
            line["allocations_per_step"] = static_cast<double>(alloc) / steps;
            line["explicit_bound_s"] = first.explicit_stable_dt;
            line["dt_s"] = dt;
            line["balance_relative_error"] = evaluate_fluid_balance(balance, inv).relative_error;
            std::printf("%s\n", line.dump().c_str());
        }
    }
    return 0;
}
