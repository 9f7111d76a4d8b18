// Mechanics-only steps of the model-B reference specimen (200 x 200 mm, 20 mm hole,
// r 0.5-1.0 mm, ~19,000 particles) bonded under servo confinement (10 MPa on x,
// 5 MPa on y). Prints one JSON line per thread count:
//   {"benchmark": "mechanics-B", "particles": N, "threads": T, "steps": S,
//    "particle_steps_per_s": X, "seconds": [...]}
// and then, from one more run of S steps with the engine's stage timers on, one line per
// stage of the step (Simulation::step):
//   {"benchmark": "stage-bonds-B", "particles": N, "threads": T, "steps": S,
//    "particle_steps_per_s": N S / stage seconds, "fraction_of_step": F}
// Usage: bench_mechanics [steps] [repeats] [dashpots, e.g. semi_implicit or
// pairwise_implicit/forward]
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

    CaseConfig config = bench::model_b_specimen();
    config.damping = bench::damping_argument(argc > 3 ? argv[3] : nullptr);
    const char* scheme_name = argc > 3 ? argv[3] : "default";

    for (int threads : {1, 2}) {
        omp_set_num_threads(threads);
        std::vector<double> seconds;
        std::size_t particles = 0;
        double time_step = 0.0;
        StepStageTimes stages;
        for (int r = 0; r <= repeats; ++r) {
            const bool timed_stages = r == repeats; // the extra run
            Specimen specimen = build_specimen(config, {true, true, true, true});
            Simulation& sim = *specimen.simulation;
            sim.walls()[WallSide::right].control = WallControl::servo;
            sim.walls()[WallSide::right].target_stress = 10e6;
            sim.walls()[WallSide::top].control = WallControl::servo;
            sim.walls()[WallSide::top].target_stress = 5e6;
            particles = sim.particles().size();
            time_step = sim.time_step();
            sim.run(200); // warm-up: first neighbour build, walls start to load
            sim.time_stages(timed_stages);
            const auto start = std::chrono::steady_clock::now();
            sim.run(steps);
            const double elapsed =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            if (timed_stages)
                stages = sim.stage_times();
            else
                seconds.push_back(elapsed);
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
        line["dashpot_scheme"] = scheme_name;
        line["time_step_s"] = time_step;
        std::cout << line.dump() << std::endl;
        double total = 0.0;
        for (double t : stages.seconds)
            total += t;
        for (std::size_t k = 0; k < step_stage_count; ++k) {
            if (stages.seconds[k] <= 0.0)
                continue;
            nlohmann::ordered_json stage;
            stage["benchmark"] = std::string("stage-") + step_stage_names[k] + "-B";
            stage["particles"] = particles;
            stage["threads"] = threads;
            stage["steps"] = steps;
            stage["particle_steps_per_s"] =
                static_cast<double>(particles) * static_cast<double>(steps) / stages.seconds[k];
            stage["fraction_of_step"] = stages.seconds[k] / total;
            std::cout << stage.dump() << std::endl;
        }
    }
    return 0;
}
