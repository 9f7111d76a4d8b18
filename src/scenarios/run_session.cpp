#include "scenarios/run_session.hpp"

#include "core/error.hpp"
#include "core/wall_clock.hpp"
#include "hfdem/version.hpp"
#include "scenarios/specimen_setup.hpp"

#include <fmt/format.h>
#include <iostream>
#include <omp.h>
#include <stdexcept>
#include <utility>

namespace hfdem {

RunSession::RunSession(const CaseConfig& config, const RunOptions& options, std::string scenario)
    : config_(config), options_(options), scenario_(std::move(scenario)),
      fingerprint_(case_fingerprint(config)), start_(std::chrono::steady_clock::now()),
      last_checkpoint_time_(start_), progress_(ProgressLine::for_stderr(scenario_, options.quiet)) {
    omp_set_num_threads(options.threads);
    if (options.progress)
        progress_.observe(options.progress);
}

double RunSession::wall_seconds() const {
    return seconds_since(start_);
}

Checkpoint RunSession::read_checkpoint(std::unique_ptr<Simulation>& restored) {
    Checkpoint checkpoint = hfdem::read_checkpoint(options_.checkpoint_file, fingerprint_);
    restored = std::make_unique<Simulation>(Particles{}, Walls{}, mechanics_parameters(config_));
    const FluidParameters fluid = fluid_parameters(config_);
    try {
        restored->restore(checkpoint.simulation, &fluid);
    } catch (const std::invalid_argument& e) {
        throw CheckpointError(
            fmt::format("checkpoint {} refused: {}", options_.checkpoint_file.string(), e.what()));
    }
    last_checkpoint_step_ = restored->step_count();
    earlier_wall_seconds_ = checkpoint.wall_seconds;
    if (checkpoint.hfdem_version != version_string)
        std::cerr << fmt::format("hfdem: warning: the checkpoint was written by hfdem {}, this is "
                                 "hfdem {}; the results may differ from those of an "
                                 "uninterrupted run\n",
                                 checkpoint.hfdem_version, version_string);
    // Said even when quiet (it is not progress): a batch's log shows that the case went on.
    std::cerr << fmt::format("[{}] resuming from {} at step {} (t = {:.6g} s)\n", scenario_,
                             options_.checkpoint_file.string(), restored->step_count(),
                             restored->time());
    return checkpoint;
}

bool RunSession::checkpoint_due(std::int64_t step) const {
    const CheckpointConfig& c = config_.checkpoint;
    return (c.interval_steps > 0 && step - last_checkpoint_step_ >= c.interval_steps) ||
           (c.interval_wall_s > 0.0 && seconds_since(last_checkpoint_time_) >= c.interval_wall_s);
}

void RunSession::write_checkpoint(const Simulation& simulation, ScenarioSection section) {
    if (options_.checkpoint_file.empty())
        return;
    check_health(simulation);
    Checkpoint checkpoint;
    checkpoint.case_fingerprint = fingerprint_;
    checkpoint.hfdem_version = version_string;
    checkpoint.wall_seconds = total_wall_seconds();
    checkpoint.simulation = simulation.state();
    checkpoint.scenario = std::move(section);
    const auto start = std::chrono::steady_clock::now();
    const std::size_t bytes = hfdem::write_checkpoint(options_.checkpoint_file, checkpoint);
    last_checkpoint_time_ = std::chrono::steady_clock::now();
    last_checkpoint_step_ = simulation.step_count();
    progress_.message(fmt::format("checkpoint at step {}: {:.3g} MB in {:.3g} s",
                                  simulation.step_count(), 1e-6 * static_cast<double>(bytes),
                                  seconds_since(start)));
}

void RunSession::check_health(const Simulation& simulation) const {
    if (const auto diagnosis = check_numerical_health(simulation, limits_))
        throw SimulationError(diagnosis->message());
}

void RunSession::poll_stop_request(RunLoop& loop, std::function<void(double wall)> report,
                                   std::int64_t period) {
    loop.after_step(every_steps(period), [this, &loop, report = std::move(report)] {
        if (report) {
            const double wall = wall_seconds();
            if (progress_.due(wall))
                report(wall);
        }
        if (options_.stop_signal)
            if (const int signal = options_.stop_signal(); signal != 0)
                loop.interrupt(signal);
    });
}

} // namespace hfdem
