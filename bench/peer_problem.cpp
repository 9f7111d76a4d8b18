// The problem of the peer comparison (bench/peers/): the model-B specimen of
// bench_mechanics (200 x 200 mm, 20 mm hole, r 0.5-1.0 mm, E_p 84 GPa, alpha 0.7,
// density 2620), bonded, without walls or gravity, with unbreakable bonds and small
// seeded random initial velocities so that every step has work to do.
//
//   peer_problem [--steps S] [--threads T] [--repeats R] [--write FILE] [--speed V] [--no-run]
//                [--dashpots SCHEME[/SWEEP]]   (e.g. pairwise_implicit/forward; default: the
//                                                engine's defaults)
//
// --write FILE writes the problem as a neutral text file that the peers' input
// generators (bench/peers/make_inputs.py) read, so that every code runs the same
// particles and bonds:
//   hfdem-peer-problem 1
//   density RHO / thickness T / young_modulus E / stiffness_ratio ALPHA /
//   friction MU / damping_beta BETA / time_step DT / contact_normal_stiffness KN /
//   contact_shear_stiffness KS        (one "name value" per line; KN, KS: bond means)
//   particles N                       then N lines: x y r mass vx vy
//   bonds M                           then M lines: i j L0 k_n k_s k_theta
// (SI units, 0-based particle indices, mass = rho pi r^2 t.) Unless --no-run, it then
// runs S mechanics steps on T threads, R times from the same initial state (default
// 1), and prints one JSON line:
//   {"code": "hfdem", "particles": N, "threads": T, "steps": S, "bonds": M,
//    "time_step": DT, "seconds": [X...], "particle_steps_per_s": Y}
// with Y from the fastest of the R runs. Only the stepping loop is timed: the packing,
// the bonding and the first neighbour build (done by the stable time step estimate)
// are set-up.
//
// Every code runs the same step DT: the automatic step of the semi-implicit dashpots,
// whose translational dashpots are explicit as the peers' are (LAMMPS's gran/hooke
// dashpots, ESyS's and YADE's viscous damping). hfdem's own default step, the springs'
// spectral limit that its pairwise-implicit dashpots allow (docs/damping-and-time-
// step.md), is about 6 times longer on this problem, and LAMMPS blows up at it (atoms
// lost within 1,500 steps); the comparison is of the cost of a step, which does not depend on DT
// while no neighbour list is rebuilt. hfdem steps with its default scheme (or --dashpots) at DT and
// reports its own automatic step as "own_time_step".
#include "core/random.hpp"
#include "io/case_config.hpp"
#include "model_b_specimen.hpp"
#include "scenarios/specimen_setup.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <omp.h>
#include <string>
#include <string_view>
#include <vector>

using namespace hfdem;

namespace {

struct Options {
    std::int64_t steps = 2000;
    int threads = 1;
    int repeats = 1;
    std::string write_path;
    double speed = 0.05; // m/s: largest initial speed of a particle
    bool run = true;
    const char* dashpots = nullptr; // --dashpots SCHEME[/SWEEP]; null: the defaults
};

Options parse(int argc, char** argv) {
    Options o;
    for (int k = 1; k < argc; ++k) {
        const std::string_view a = argv[k];
        const bool has_value = k + 1 < argc;
        if (a == "--steps" && has_value)
            o.steps = std::atoll(argv[++k]);
        else if (a == "--threads" && has_value)
            o.threads = std::atoi(argv[++k]);
        else if (a == "--repeats" && has_value)
            o.repeats = std::atoi(argv[++k]);
        else if (a == "--write" && has_value)
            o.write_path = argv[++k];
        else if (a == "--speed" && has_value)
            o.speed = std::atof(argv[++k]);
        else if (a == "--no-run")
            o.run = false;
        else if (a == "--dashpots" && has_value)
            o.dashpots = argv[++k];
        else {
            std::cerr << "usage: peer_problem [--steps S] [--threads T] [--repeats R] "
                         "[--write FILE] [--speed V] [--no-run] "
                         "[--dashpots SCHEME[/SWEEP]]\n";
            std::exit(2);
        }
    }
    if (o.steps < 1 || o.threads < 1 || o.repeats < 1) {
        std::cerr << "peer_problem: --steps, --threads and --repeats must be >= 1\n";
        std::exit(2);
    }
    return o;
}

CaseConfig model_b() {
    CaseConfig config = bench::model_b_specimen();
    // Unbreakable bonds: the comparison is of the bonded mechanics step.
    config.rock.tensile_strength = 1e30;
    config.rock.shear_strength = 1e30;
    return config;
}

void write_problem(const std::string& path, const CaseConfig& config, const Simulation& sim,
                   double time_step) {
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (!f) {
        std::cerr << "peer_problem: cannot write " << path << "\n";
        std::exit(1);
    }
    const Particles& p = sim.particles();
    const Bonds& bonds = sim.bonds();
    double kn_sum = 0.0, ks_sum = 0.0;
    for (const Bond& b : bonds) {
        kn_sum += b.normal_stiffness;
        ks_sum += b.shear_stiffness;
    }
    const double count = static_cast<double>(bonds.size());
    std::fprintf(f, "hfdem-peer-problem 1\n");
    std::fprintf(f, "density %.17g\n", config.rock.density);
    std::fprintf(f, "thickness %.17g\n", config.rock.thickness);
    std::fprintf(f, "young_modulus %.17g\n", config.rock.young_modulus);
    std::fprintf(f, "stiffness_ratio %.17g\n", config.rock.stiffness_ratio);
    std::fprintf(f, "friction %.17g\n", config.rock.friction);
    std::fprintf(f, "damping_beta %.17g\n", config.damping.beta);
    std::fprintf(f, "time_step %.17g\n", time_step);
    std::fprintf(f, "contact_normal_stiffness %.17g\n", kn_sum / count);
    std::fprintf(f, "contact_shear_stiffness %.17g\n", ks_sum / count);
    std::fprintf(f, "particles %zu\n", p.size());
    for (std::size_t k = 0; k < p.size(); ++k)
        std::fprintf(f, "%.17g %.17g %.17g %.17g %.17g %.17g\n", p.position[k].x, p.position[k].y,
                     p.radius[k], p.mass[k], p.velocity[k].x, p.velocity[k].y);
    std::fprintf(f, "bonds %zu\n", bonds.size());
    for (const Bond& b : bonds)
        std::fprintf(f, "%d %d %.17g %.17g %.17g %.17g\n", b.i, b.j, b.rest_distance,
                     b.normal_stiffness, b.shear_stiffness, b.rotational_stiffness);
    std::fclose(f);
}

// The specimen of the problem with its seeded random initial velocities, uniform in
// the disk of radius `speed`.
Specimen make_problem(const CaseConfig& config, double speed_limit) {
    Specimen specimen = build_specimen(config, {false, false, false, false});
    Random random(12345);
    for (auto& v : specimen.simulation->particles().velocity) {
        const double speed = speed_limit * std::sqrt(random.uniform());
        const double angle = 2.0 * std::numbers::pi * random.uniform();
        v = {speed * std::cos(angle), speed * std::sin(angle)};
    }
    return specimen;
}

// The step every code runs (see the header): the automatic step of the same specimen
// with the semi-implicit dashpots.
double common_time_step(const CaseConfig& config) {
    CaseConfig explicit_dashpots = config;
    explicit_dashpots.damping.scheme = DashpotScheme::semi_implicit;
    explicit_dashpots.time.step_estimate = TimeStepEstimate::automatic;
    return build_specimen(explicit_dashpots, {false, false, false, false}).simulation->time_step();
}

} // namespace

int main(int argc, char** argv) {
    const Options options = parse(argc, argv);
    omp_set_num_threads(options.threads);
    CaseConfig config = model_b();
    if (options.dashpots != nullptr)
        config.damping = bench::damping_argument(options.dashpots);

    const double time_step = common_time_step(config);
    std::vector<double> seconds;
    std::size_t particles = 0, bonds = 0;
    double own_time_step = 0.0;
    bool intact = true;
    for (int r = 0; r < options.repeats; ++r) {
        Specimen specimen = make_problem(config, options.speed);
        Simulation& sim = *specimen.simulation;
        own_time_step = sim.time_step();
        sim.set_time_step(time_step);
        if (r == 0 && !options.write_path.empty())
            write_problem(options.write_path, config, sim, time_step);
        if (!options.run)
            return 0;
        particles = sim.particles().size();
        bonds = sim.bonds().size();
        const auto start = std::chrono::steady_clock::now();
        sim.run(options.steps);
        seconds.push_back(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        intact = intact && sim.intact_bond_count() == bonds;
    }
    const double best = *std::min_element(seconds.begin(), seconds.end());

    nlohmann::ordered_json line;
    line["code"] = "hfdem";
    line["particles"] = particles;
    line["threads"] = options.threads;
    line["steps"] = options.steps;
    line["bonds"] = bonds;
    line["time_step"] = time_step;
    line["own_time_step"] = own_time_step;
    line["seconds"] = seconds;
    line["particle_steps_per_s"] =
        static_cast<double>(particles) * static_cast<double>(options.steps) / best;
    std::cout << line.dump() << std::endl;
    return intact ? 0 : 3;
}
