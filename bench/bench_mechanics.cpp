// Mechanics-only steps of the model-B reference specimen (200 x 200 mm, 20 mm hole,
// r 0.5-1.0 mm, ~19,000 particles) bonded under servo confinement (10 MPa on x,
// 5 MPa on y). Prints one JSON line per thread count:
//   {"benchmark": "mechanics-B", "particles": N, "threads": T, "steps": S,
//    "particle_steps_per_s": X, "seconds": [...]}
// Usage: bench_mechanics [steps] [repeats]
#include "io/case_config.hpp"
#include "model_b_specimen.hpp"
#include "scenarios/specimen_setup.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>
#include <omp.h>

using namespace hfdem;

int main(int argc, char** argv) {
    const std::int64_t steps = argc > 1 ? std::atoll(argv[1]) : 2000;
    const int repeats = argc > 2 ? std::atoi(argv[2]) : 3;

    const CaseConfig config = bench::model_b_specimen();

    for (int threads : {1, 2}) {
        omp_set_num_threads(threads);
        std::vector<double> seconds;
        std::size_t particles = 0;
        for (int r = 0; r < repeats; ++r) {
            Specimen specimen = build_specimen(config, {true, true, true, true});
            Simulation& sim = *specimen.simulation;
            sim.walls()[WallSide::right].control = WallControl::servo;
            sim.walls()[WallSide::right].target_stress = 10e6;
            sim.walls()[WallSide::top].control = WallControl::servo;
            sim.walls()[WallSide::top].target_stress = 5e6;
            particles = sim.particles().size();
            sim.run(200); // warm-up: first neighbour build, walls start to load
            const auto start = std::chrono::steady_clock::now();
            sim.run(steps);
            seconds.push_back(
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        }
        std::vector<double> sorted = seconds;
        std::sort(sorted.begin(), sorted.end());
        const double median = sorted[sorted.size() / 2];
        nlohmann::ordered_json line;
        line["benchmark"] = "mechanics-B";
        line["particles"] = particles;
        line["threads"] = threads;
        line["steps"] = steps;
        line["particle_steps_per_s"] =
            static_cast<double>(particles) * static_cast<double>(steps) / median;
        line["seconds"] = seconds;
        std::cout << line.dump() << std::endl;
    }
    return 0;
}
