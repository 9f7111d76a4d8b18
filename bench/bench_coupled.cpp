// Cost of the fluid stage as a fraction of the coupled step (spec sections 8-9) on the
// 200 x 200 mm, 20 mm hole reference specimens of models B (r 0.5-1.0 mm, ~19,800
// particles) and A (r 0.5-2.5 mm, ~6,500 particles), with an open, pressurized crack
// whose domains the explicit scheme could not step stably (dt > its bound).
//
// Set-up per model (once, one thread; the open crack is made, not grown: growing it by
// injection takes far longer than a benchmark's set-up, see prepare()):
//   1. the specimen in four walls, confined as a hydrofrac case is (10 MPa on x, 5 MPa
//      on y: the scenario's confinement phase, its ramp and its equilibrium checks, at
//      the defaults of [confinement]; a fixed count of servo steps overshot the targets
//      ten-fold at the spectral step);
//   2. every bond crossing the line y = centre with its midpoint within
//      `crack_half_length` of the centre broken (a frictional contact from then on);
//   3. the fluid on (w0 of the model, mu = 1e-4 Pa s, K_f = 2 GPa, sides drained at
//      0 Pa) and the injection `injection_rate` into the borehole;
//   4. the crack faces pushed apart by an elliptic opening (Model::crack_opening at
//      the centre), the borehole and the crack domains filled to `fill_pressure`;
//   5. `opening_steps` coupled steps: the pressurized crack settles (it stays open at
//      tens of micrometres, a few bonds at its tips break).
// That state is then timed, each repeat from a fresh restore():
//   (a) N coupled steps (the injection goes on);
//   (b) N steps of the same state with the fluid off (state.fluid.enabled = false);
// fraction = (t_coupled - t_mechanics) / t_coupled, medians of R repeats, 1 and 2
// threads, and the fluid stage's own per-part timers (FluidCoupling::statistics().times)
// of the timed coupled steps: adjacency, topology, volumes, apertures, solve, forces.
//
// Prints JSON lines (particle_steps_per_s: particles x steps / median seconds):
//   {"benchmark": "setup-B", ...}                     the state that is timed
//   {"benchmark": "coupled-B", "particles": N, "threads": T, "steps": S,
//    "particle_steps_per_s": X, "seconds": [...]}
//   {"benchmark": "mechanics-B", ...}                 the same state, fluid off
//   {"benchmark": "stage-fluid-B", "threads": T, "fraction_of_step": F,
//    "fluid_seconds_per_step": ..., "topology_changes": ..., "max_aperture_m": ...,
//    "dt_over_explicit_bound": ..., "parts_ms_per_step": {...}}
//   {"benchmark": "time-to-solution-B", "threads": T, "time_step_s": dt,
//    "steps_per_simulated_ms": 1e-3 / dt, "coupled_steps_per_s": S / median seconds,
//    "minutes_per_100ms_of_injection": ...}  what a run of this model costs at the
//                                           case's automatic step (the coupled rate)
// and likewise for A. Every line of a timed run carries "flow_interval_steps" (k: the
// multi-rate flow, docs/fluid-coupling.md); with several k the runs of each thread count
// alternate between them (the set-up, with k = 1, is shared), so that they are compared
// back to back.
// Usage: bench_coupled [steps] [repeats] [models] [dashpots, e.g. pairwise_implicit/forward]
// [flow intervals]
//   (models: "BA" (default), "B" or "A"; scheme: pairwise_implicit (the default),
//   semi_implicit or lagged; flow intervals: k values separated by commas, e.g. "1,4";
//   default 1)
#include "io/case_config.hpp"
#include "model_b_specimen.hpp"
#include "scenarios/confinement.hpp"
#include "scenarios/specimen_setup.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <omp.h>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

using namespace hfdem;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

double median(std::vector<double> values) {
    std::sort(values.begin(), values.end());
    return values[values.size() / 2];
}

// The set-up of the benchmark (see the header comment).
constexpr double confinement_x = 10e6;     // Pa, left and right walls
constexpr double confinement_y = 5e6;      // Pa, bottom and top walls
constexpr double crack_half_length = 0.06; // m from the hole's centre, both wings
constexpr double opening_decay = 0.06;     // m from the line: the displacement fades to 0
constexpr double fill_pressure = 15e6;     // Pa in the borehole and the crack once filled
constexpr double injection_rate = 0.05;    // m^3/s (per metre of thickness)
constexpr std::int64_t opening_steps = 1000;
constexpr std::int64_t warm_up_steps = 20; // before each timed run: caches, first rebuild

struct Model {
    std::string name;
    double radius_max = 0.0;
    double young_modulus = 0.0;
    double stiffness_ratio = 0.0;
    double tensile_strength = 0.0;
    double shear_strength = 0.0;
    double zero_load_aperture = 0.0;
    // m, at the centre (elliptic profile): wide enough that dt exceeds the explicit
    // bound of the crack domains (V_r / (K_f sum C) grows with the particle size)
    double crack_opening = 0.0;
};

DampingParameters dashpots; // from the command line

CaseConfig model_config(const Model& m) {
    CaseConfig config;
    config.packing.shape.outline = SpecimenShape::Outline::rectangle;
    config.packing.shape.width = 0.2;
    config.packing.shape.height = 0.2;
    config.packing.shape.borehole_diameter = 0.02;
    config.packing.radius_min = 0.5e-3;
    config.packing.radius_max = m.radius_max;
    config.rock.young_modulus = m.young_modulus;
    config.rock.stiffness_ratio = m.stiffness_ratio;
    config.rock.tensile_strength = m.tensile_strength;
    config.rock.shear_strength = m.shear_strength;
    config.fluid.channel.zero_load_aperture = m.zero_load_aperture;
    config.fluid.fluid.viscosity = 1e-4;
    config.fluid.fluid.bulk_modulus = 2e9; // the sides stay drained at 0 Pa (the default)
    config.damping = dashpots;
    config.confinement.stress_x = confinement_x;
    config.confinement.stress_y = confinement_y;
    return config;
}

// What the fluid stage's statistics say about the current state.
struct FluidSnapshot {
    double max_aperture = 0.0;
    double dt_over_bound = 0.0;
    double borehole_pressure = 0.0;
    double max_pressure = 0.0;
    std::int64_t topology_changes = 0;
    int cg_iterations = 0;
    int saturated_domains = 0;
};

FluidSnapshot fluid_snapshot(const Simulation& sim) {
    const FluidCoupling& fluid = sim.fluid();
    FluidSnapshot s;
    for (const double w : fluid.aperture())
        s.max_aperture = std::max(s.max_aperture, w);
    const double bound = fluid.statistics().last_step.explicit_stable_dt;
    s.dt_over_bound = std::isfinite(bound) && bound > 0.0 ? sim.time_step() / bound : 0.0;
    s.borehole_pressure = fluid.borehole_pressure();
    for (const double p : fluid.inventory().pressure)
        s.max_pressure = std::max(s.max_pressure, p);
    s.topology_changes = fluid.statistics().topology_changes;
    s.cg_iterations = fluid.statistics().last_step.cg_iterations;
    s.saturated_domains = fluid.statistics().last_step.saturated_domains;
    return s;
}

nlohmann::ordered_json snapshot_json(const FluidSnapshot& s) {
    nlohmann::ordered_json j;
    j["max_aperture_m"] = s.max_aperture;
    j["dt_over_explicit_bound"] = s.dt_over_bound;
    j["borehole_pressure_pa"] = s.borehole_pressure;
    j["max_pressure_pa"] = s.max_pressure;
    j["topology_changes"] = s.topology_changes;
    j["cg_iterations"] = s.cg_iterations;
    j["saturated_domains"] = s.saturated_domains;
    return j;
}

struct Prepared {
    CaseConfig config;
    FluidParameters fluid;
    SimulationState state; // fluid on, crack open: what every timed run starts from
};

// Builds, confines, cracks and pressurizes the specimen of model m.
Prepared prepare(const Model& m) {
    omp_set_num_threads(1);
    const auto start = Clock::now();
    Prepared out;
    out.config = model_config(m);
    out.fluid = fluid_parameters(out.config);
    Specimen specimen = build_specimen(out.config, {true, true, true, true});
    Simulation& sim = *specimen.simulation;
    const ConfinementOutcome confined = confine_specimen(sim, out.config.confinement);
    const double confined_s = seconds_since(start);

    // The crack: bonds whose ends lie on both sides of y = centre (a centre on the line
    // counts as above), midpoint within crack_half_length of the centre in x.
    const Vec2 centre = out.config.packing.shape.centre();
    const Particles& p = sim.particles();
    std::int64_t broken = 0, filled_domains = 0;
    for (Bond& b : sim.bonds()) {
        const Vec2 xi = p.position[static_cast<std::size_t>(b.i)];
        const Vec2 xj = p.position[static_cast<std::size_t>(b.j)];
        const bool above_i = xi.y >= centre.y, above_j = xj.y >= centre.y;
        if (b.intact && above_i != above_j &&
            std::abs(0.5 * (xi.x + xj.x) - centre.x) <= crack_half_length) {
            b.intact = false;
            ++broken;
        }
    }

    const auto intact_before = static_cast<std::int64_t>(sim.intact_bond_count());
    const SpecimenShape& shape = out.config.packing.shape;
    sim.enable_fluid(out.fluid, borehole_ring_particles(specimen.packing), shape.width,
                     shape.height);
    sim.fluid().set_injection_rate(injection_rate);
    // Opens the crack: every particle within crack_half_length of the centre in x moves
    // away from the line by half the elliptic opening at its x, fading linearly to
    // nothing at opening_decay from the line (a smooth field: the rock around is
    // compressed, not torn). The fluid is on already, so the opened volume is pore
    // space that the injection has to fill.
    Particles& q = sim.particles();
    for (std::size_t k = 0; k < q.size(); ++k) {
        const double x = (q.position[k].x - centre.x) / crack_half_length;
        const double dy = q.position[k].y - centre.y;
        if (std::abs(x) >= 1.0 || std::abs(dy) >= opening_decay)
            continue;
        const double half = 0.5 * m.crack_opening * std::sqrt(1.0 - x * x);
        q.position[k].y += (dy >= 0.0 ? half : -half) * (1.0 - std::abs(dy) / opening_decay);
    }
    // Filling the opened crack by the injection alone takes far longer than a set-up
    // (tried on model A: 0.5 m^3/s for 3,000 steps saturated 4 of its domains, one
    // after the other through the channels, while the unfilled crack closed from 28 to
    // 7 um), so the fill is written into the state: the borehole and every domain beside
    // a crack channel saturated at fill_pressure (E17: V_f = V_p + P V_r / K_f), the
    // added volume booked as injected so that the balance still closes.
    sim.step(); // V_r and the apertures at the opened positions
    SimulationState filled = sim.state();
    {
        const FluidCoupling& fluid = sim.fluid();
        const auto sources = fluid.channel_sources();
        const auto channels = fluid.network().channels();
        std::vector<std::int32_t> crack_domains{fluid.network().borehole_domain()};
        for (std::size_t k = 0; k < channels.size(); ++k) {
            if (sources[k].contact)
                continue;
            const Bond& bond = sim.bonds()[static_cast<std::size_t>(sources[k].index)];
            if (bond.i != channels[k].i || bond.j != channels[k].j)
                throw std::logic_error("channel and source disagree");
            if (bond.intact)
                continue;
            for (const std::int32_t side : {channels[k].plus_side, channels[k].minus_side})
                if (is_domain(side))
                    crack_domains.push_back(side);
        }
        std::sort(crack_domains.begin(), crack_domains.end());
        crack_domains.erase(std::unique(crack_domains.begin(), crack_domains.end()),
                            crack_domains.end());
        DomainInventory& inv = filled.fluid.inventory;
        for (const std::int32_t d : crack_domains) {
            const auto u = static_cast<std::size_t>(d);
            const double target =
                inv.pore_volume(u) + fill_pressure * inv.apparent_volume[u] / inv.bulk_modulus;
            if (target > inv.fluid_volume[u]) {
                filled.fluid.balance.add_injected(target - inv.fluid_volume[u]);
                inv.fluid_volume[u] = target;
            }
        }
        inv.refresh_pressures();
        filled_domains = static_cast<std::int64_t>(crack_domains.size());
    }
    sim.restore(filled, &out.fluid);
    for (std::int64_t done = 0; done < opening_steps; done += 250) {
        sim.run(250);
        const FluidSnapshot s = fluid_snapshot(sim);
        std::cerr << "[" << m.name << "] opening step " << done + 250
                  << ": borehole P = " << s.borehole_pressure * 1e-6
                  << " MPa, max P = " << s.max_pressure * 1e-6
                  << " MPa, max w = " << s.max_aperture * 1e6
                  << " um, dt/bound = " << s.dt_over_bound << ", cg = " << s.cg_iterations
                  << ", sat = " << s.saturated_domains
                  << ", topology changes = " << s.topology_changes
                  << ", intact bonds = " << sim.intact_bond_count() << "\n";
    }
    out.state = sim.state();

    nlohmann::ordered_json line;
    line["benchmark"] = "setup-" + m.name;
    line["particles"] = sim.particles().size();
    line["bonds"] = sim.bonds().size();
    line["time_step_s"] = sim.time_step();
    line["confinement_steps"] = confined.steps;
    line["confinement_converged"] = confined.converged;
    line["wall_stress_x_pa"] = sim.wall_stress(WallSide::right);
    line["wall_stress_y_pa"] = sim.wall_stress(WallSide::top);
    line["crack_bonds_broken"] = broken;
    line["bonds_broken_by_opening"] =
        intact_before - static_cast<std::int64_t>(sim.intact_bond_count());
    line["crack_opening_m"] = m.crack_opening;
    line["filled_domains"] = filled_domains;
    line["fill_pressure_pa"] = fill_pressure;
    line["injection_rate_m3_s"] = injection_rate;
    line["opening_steps"] = opening_steps;
    line["domains"] = sim.fluid().network().domain_count();
    line["channels"] = sim.fluid().network().channels().size();
    line["state"] = snapshot_json(fluid_snapshot(sim));
    line["confine_seconds"] = confined_s;
    line["fluid_balance_relative_error"] = sim.fluid().balance_report().relative_error;
    line["setup_seconds"] = seconds_since(start);
    std::cout << line.dump() << std::endl;
    return out;
}

std::unique_ptr<Simulation> restored(const Prepared& prep, const SimulationState& state) {
    auto sim = std::make_unique<Simulation>(state.particles, state.walls,
                                            mechanics_parameters(prep.config));
    sim->restore(state, state.fluid.enabled ? &prep.fluid : nullptr);
    return sim;
}

// One timed run: seconds, and what the steps did (neighbour rebuilds, CG iterations).
struct TimedRun {
    double seconds = 0.0;
    FluidStageTimes times; // of these steps
    std::int64_t rebuilds = 0;
    std::int64_t cg_iterations = 0;
    ApparentVolumeStatistics volumes; // of these steps
};

TimedRun time_steps(Simulation& sim, std::int64_t steps) {
    sim.run(warm_up_steps);
    TimedRun run;
    const std::int64_t rebuilds = sim.neighbour_rebuilds();
    const FluidStageTimes before = sim.fluid().statistics().times;
    const ApparentVolumeStatistics volumes_before = sim.fluid().statistics().volumes;
    const auto start = Clock::now();
    for (std::int64_t k = 0; k < steps; ++k) {
        const std::int64_t flows = sim.fluid().statistics().flow_steps;
        sim.step();
        // last_step is that of the last flow step (multi-rate flow: not every step).
        if (sim.fluid().statistics().flow_steps != flows)
            run.cg_iterations += sim.fluid().statistics().last_step.cg_iterations;
    }
    run.seconds = seconds_since(start);
    run.rebuilds = sim.neighbour_rebuilds() - rebuilds;
    const FluidStageTimes& after = sim.fluid().statistics().times;
    const ApparentVolumeStatistics& volumes = sim.fluid().statistics().volumes;
    run.volumes = {volumes.full_passes - volumes_before.full_passes,
                   volumes.domain_updates - volumes_before.domain_updates,
                   volumes.bound_misses - volumes_before.bound_misses};
    run.times = {after.adjacency - before.adjacency, after.topology - before.topology,
                 after.volumes - before.volumes,     after.apertures - before.apertures,
                 after.solve - before.solve,         after.forces - before.forces};
    return run;
}

// The k values of the command line ("1,4": 1 and 4).
std::vector<std::int64_t> flow_intervals_argument(const char* text) {
    std::vector<std::int64_t> ks;
    const std::string list = text != nullptr ? text : "1";
    for (std::size_t start = 0; start <= list.size();) {
        const std::size_t end = std::min(list.find(',', start), list.size());
        const std::int64_t k = std::atoll(list.substr(start, end - start).c_str());
        if (k < 1)
            throw std::invalid_argument("flow intervals: expected integers >= 1, e.g. 1,4");
        ks.push_back(k);
        start = end + 1;
    }
    return ks;
}

// What the repeats of one (threads, k) measured.
struct Measured {
    std::vector<double> coupled, mechanics;
    FluidSnapshot after;
    std::int64_t changes = 0;
    double max_ratio = 0.0;
    std::int64_t flow_steps = 0, early_flow_steps = 0;
    TimedRun wet_run, dry_run; // the last repeat's
};

void report(const Model& m, const Prepared& prep, std::int64_t steps, int threads, std::int64_t k,
            const Measured& run) {
    const std::size_t particles = prep.state.particles.size();
    const auto rate = [&](double seconds) {
        return static_cast<double>(particles) * static_cast<double>(steps) / seconds;
    };
    const double tc = median(run.coupled), tm = median(run.mechanics);
    for (const auto& [kind, seconds, t, timed] :
         {std::tuple{"coupled-", &run.coupled, tc, &run.wet_run},
          std::tuple{"mechanics-", &run.mechanics, tm, &run.dry_run}}) {
        nlohmann::ordered_json line;
        line["benchmark"] = kind + m.name;
        line["particles"] = particles;
        line["threads"] = threads;
        line["flow_interval_steps"] = k;
        line["steps"] = steps;
        line["particle_steps_per_s"] = rate(t);
        line["seconds"] = *seconds;
        line["neighbour_rebuilds"] = timed->rebuilds;
        std::cout << line.dump() << std::endl;
    }
    nlohmann::ordered_json line;
    line["benchmark"] = "stage-fluid-" + m.name;
    line["threads"] = threads;
    line["flow_interval_steps"] = k;
    line["fraction_of_step"] = (tc - tm) / tc;
    line["fluid_seconds_per_step"] = (tc - tm) / static_cast<double>(steps);
    line["coupled_seconds_per_step"] = tc / static_cast<double>(steps);
    line["mechanics_seconds_per_step"] = tm / static_cast<double>(steps);
    line["topology_changes"] = run.changes;
    line["flow_steps"] = run.flow_steps;
    line["early_flow_steps"] = run.early_flow_steps;
    line["max_aperture_m"] = run.after.max_aperture;
    line["dt_over_explicit_bound"] = run.after.dt_over_bound;
    line["max_dt_over_explicit_bound"] = run.max_ratio;
    line["cg_iterations_per_step"] =
        static_cast<double>(run.wet_run.cg_iterations) / static_cast<double>(steps);
    line["borehole_pressure_pa"] = run.after.borehole_pressure;
    // The stage's own timers, of the last repeat.
    const FluidStageTimes& t = run.wet_run.times;
    const double per_step = 1e3 / static_cast<double>(steps);
    line["fluid_stage_ms_per_step_timed"] = t.total() * per_step;
    // The apparent volumes (docs/fluid-coupling.md): domains updated per step, and how
    // many of the steps updated every domain.
    line["volume_domain_updates_per_step"] =
        static_cast<double>(run.wet_run.volumes.domain_updates) / static_cast<double>(steps);
    line["volume_full_passes"] = run.wet_run.volumes.full_passes;
    line["volume_bound_misses"] = run.wet_run.volumes.bound_misses;
    line["parts_ms_per_step"] = {
        {"adjacency", t.adjacency * per_step}, {"topology", t.topology * per_step},
        {"volumes", t.volumes * per_step},     {"apertures", t.apertures * per_step},
        {"solve", t.solve * per_step},         {"forces", t.forces * per_step}};
    std::cout << line.dump() << std::endl;
    // Time to solution: the coupled rate at the case's own step (docs/performance.md).
    const double dt = prep.state.time_step;
    const double steps_per_second = static_cast<double>(steps) / tc;
    nlohmann::ordered_json solution;
    solution["benchmark"] = "time-to-solution-" + m.name;
    solution["threads"] = threads;
    solution["flow_interval_steps"] = k;
    solution["time_step_s"] = dt;
    solution["steps_per_simulated_ms"] = 1e-3 / dt;
    solution["coupled_steps_per_s"] = steps_per_second;
    solution["minutes_per_100ms_of_injection"] = 0.1 / dt / steps_per_second / 60.0;
    std::cout << solution.dump() << std::endl;
}

void run_model(const Model& m, std::int64_t steps, int repeats,
               const std::vector<std::int64_t>& ks) {
    const Prepared prep = prepare(m);
    SimulationState dry = prep.state;
    dry.fluid.enabled = false;
    for (int threads : {1, 2}) {
        omp_set_num_threads(threads);
        std::vector<Measured> measured(ks.size());
        for (int r = 0; r < repeats; ++r) {
            // Interleaved (coupled and mechanics, each k in turn), so that a change of the
            // machine's load hits them alike.
            for (std::size_t q = 0; q < ks.size(); ++q) {
                Measured& run = measured[q];
                Prepared with_k = prep;
                with_k.fluid.flow_interval_steps = ks[q];
                auto wet = restored(with_k, prep.state);
                const FluidStageStatistics before = wet->fluid().statistics();
                run.wet_run = time_steps(*wet, steps);
                run.coupled.push_back(run.wet_run.seconds);
                run.after = fluid_snapshot(*wet);
                const FluidStageStatistics& stats = wet->fluid().statistics();
                run.changes = run.after.topology_changes - before.topology_changes;
                run.max_ratio = stats.max_explicit_stable_dt_ratio;
                run.flow_steps = stats.flow_steps - before.flow_steps;
                run.early_flow_steps = stats.early_flow_steps - before.early_flow_steps;
                auto plain = restored(prep, dry);
                run.dry_run = time_steps(*plain, steps);
                run.mechanics.push_back(run.dry_run.seconds);
            }
        }
        for (std::size_t q = 0; q < ks.size(); ++q)
            report(m, prep, steps, threads, ks[q], measured[q]);
    }
}

} // namespace

int main(int argc, char** argv) {
    const std::int64_t steps = argc > 1 ? std::atoll(argv[1]) : 200;
    const int repeats = argc > 2 ? std::atoi(argv[2]) : 3;
    // Table 1: models B and A; the crack openings give dt / bound ~ 3 (see Model).
    const Model b{"B", 1.0e-3, 84e9, 0.7, 21e6, 249e6, 5.775e-7, 80e-6};
    const Model a{"A", 2.5e-3, 66e9, 0.55, 15.8e6, 157.5e6, 7.028e-7, 150e-6};
    const std::string models = argc > 3 ? argv[3] : "BA";
    dashpots = bench::damping_argument(argc > 4 ? argv[4] : nullptr);
    const std::vector<std::int64_t> ks = flow_intervals_argument(argc > 5 ? argv[5] : nullptr);
    for (const char name : models)
        run_model(name == 'A' ? a : b, steps, repeats, ks);
    return 0;
}
