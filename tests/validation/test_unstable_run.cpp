// A deliberately unstable run: a small bonded UCS specimen stepped at 20 x its stable
// time step (the pairwise-implicit dashpots keep it stable well beyond the springs'
// limit, 1.3-2 x the estimate: their damped modes hold to 4-7 x it on the test clusters
// of test_time_step_stability.cpp). The numerical health check, called after every chunk of steps
// as a scenario does, must stop it with a diagnosis naming the time step before any state turns
// non-finite; the same specimen at 0.8 x the stable step stays healthy. And the command line
// refuses a case file whose time step exceeds the stable one.
#include "../support/run_hfdem.hpp"
#include "../support/tiny_cases.hpp"
#include "io/case_config.hpp"
#include "scenarios/platen_test.hpp"
#include "scenarios/specimen_setup.hpp"
#include "simulation/numerical_guard.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <gtest/gtest.h>
#include <optional>
#include <string>
#include <sys/wait.h>

using namespace hfdem;
namespace fs = std::filesystem;

namespace {

using hfdem::test::tiny_ucs;

constexpr std::int64_t chunk = 10;       // steps between two health checks
constexpr std::int64_t max_steps = 2000; // the blow-up must be caught well before this
constexpr double too_large = 20.0;       // the unstable step over the stable one

// The platen test's set-up: bottom platen fixed, top platen moving down.
Specimen loaded_specimen() {
    const CaseConfig config = parse_case_text(tiny_ucs, "tiny.toml");
    Specimen specimen = build_specimen(config, platen_test_walls);
    Simulation& sim = *specimen.simulation;
    Wall& top = sim.walls()[WallSide::top];
    top.control = WallControl::velocity;
    top.inward_velocity =
        config.loading.strain_rate * (top.position - sim.walls()[WallSide::bottom].position);
    return specimen;
}

bool state_is_finite(const Simulation& sim) {
    const Particles& p = sim.particles();
    for (std::size_t k = 0; k < p.size(); ++k)
        if (!std::isfinite(p.position[k].x) || !std::isfinite(p.position[k].y) ||
            !std::isfinite(p.velocity[k].x) || !std::isfinite(p.velocity[k].y) ||
            !std::isfinite(p.spin[k]))
            return false;
    return std::isfinite(sim.kinetic_energy());
}

using hfdem::test::Outcome;
using hfdem::test::run_hfdem;

} // namespace

TEST(UnstableRun, TooLargeATimeStepIsDiagnosedBeforeAnythingIsNonFinite) {
    Specimen specimen = loaded_specimen();
    Simulation& sim = *specimen.simulation;
    const double stable = specimen.stable_time_step;
    ASSERT_GT(stable, 0.0);
    EXPECT_EQ(sim.stable_time_step_estimate(), stable); // the set-up's, not recomputed
    const double dt = too_large * stable;
    sim.set_time_step(dt);
    const HealthLimits limits = platen_health_limits(sim);

    std::optional<Diagnosis> diagnosis;
    while (!diagnosis && sim.step_count() < max_steps) {
        sim.run(chunk);
        diagnosis = check_numerical_health(sim, limits);
    }
    ASSERT_TRUE(diagnosis) << "no diagnosis within " << max_steps << " steps";
    // Caught as runaway energy, while every value is still finite: nothing non-finite
    // would have reached an output file.
    EXPECT_EQ(diagnosis->what, "runaway kinetic energy") << diagnosis->message();
    EXPECT_TRUE(state_is_finite(sim)) << diagnosis->message();
    const std::string message = diagnosis->message();
    EXPECT_NE(message.find(fmt::format("the time step {:.4g} s is too large", dt)),
              std::string::npos)
        << message;
    EXPECT_NE(message.find(fmt::format("the stable step is about {:.4g} s", stable)),
              std::string::npos)
        << message;
    EXPECT_NE(message.find(fmt::format("({:.3g} x too large)", too_large)), std::string::npos)
        << message;
    EXPECT_NE(message.find(fmt::format("step {}", sim.step_count())), std::string::npos) << message;
    std::printf("diagnosed at step %lld: %s\n", static_cast<long long>(sim.step_count()),
                message.c_str());
}

TEST(UnstableRun, TheSameSpecimenAtAStableStepStaysHealthy) {
    Specimen specimen = loaded_specimen();
    Simulation& sim = *specimen.simulation;
    sim.set_time_step(0.8 * specimen.stable_time_step);
    const HealthLimits limits = platen_health_limits(sim);
    while (sim.step_count() < max_steps) {
        sim.run(chunk);
        const auto diagnosis = check_numerical_health(sim, limits);
        ASSERT_FALSE(diagnosis) << diagnosis->message();
    }
    EXPECT_GT(sim.kinetic_energy(), 0.0); // the platen did load it
}

TEST(UnstableRun, TheCommandLineRefusesATimeStepAboveTheStableOne) {
    const fs::path dir = fs::temp_directory_path() / "hfdem-unstable-cli";
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::string text = tiny_ucs;
    text.replace(text.find("[time]\n"), 7, "[time]\ntime_step_s = 1e-3\n");
    std::ofstream(dir / "case.toml") << text;
    const Outcome o = run_hfdem("run " + (dir / "case.toml").string() + " --quiet --out " +
                                (dir / "out").string());
    EXPECT_EQ(o.exit_code, 2) << o.output;
    EXPECT_NE(o.output.find("time.time_step_s"), std::string::npos) << o.output;
    EXPECT_NE(o.output.find("exceeds the stable time step"), std::string::npos) << o.output;
    EXPECT_FALSE(fs::exists(dir / "out")); // refused before anything is written
    // `hfdem check` runs the same validation.
    const Outcome check = run_hfdem("check " + (dir / "case.toml").string());
    EXPECT_EQ(check.exit_code, 2) << check.output;
    EXPECT_NE(check.output.find("time.time_step_s"), std::string::npos) << check.output;
    fs::remove_all(dir);
}
