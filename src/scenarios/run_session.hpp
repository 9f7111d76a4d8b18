#pragma once

// What every scenario's run shares (docs/long-runs.md): this session's clock, the
// checkpoint (reading it on --resume, its schedule, writing it), the stop-request poll
// and the progress line, and the numerical health check that comes before every
// checkpoint. A recipe holds one RunSession and registers its actions on a RunLoop.

#include "io/case_config.hpp"
#include "io/checkpoint.hpp"
#include "io/progress_line.hpp"
#include "scenarios/run_loop.hpp"
#include "scenarios/scenario_result.hpp"
#include "simulation/numerical_guard.hpp"
#include "simulation/simulation.hpp"

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace hfdem {

// The stop request is looked at, and the progress line considered, this often (in
// steps of the loop); it never changes what is computed.
inline constexpr std::int64_t stop_poll_steps = 256;

class RunSession {
  public:
    // Sets the thread count. `scenario` names the run in messages ("hydrofrac").
    RunSession(const CaseConfig& config, const RunOptions& options, std::string scenario);

    const RunOptions& options() const { return options_; }
    bool resuming() const { return options_.resume; }
    ProgressLine& progress() { return progress_; } // Wall seconds of this session so far.
    double wall_seconds() const;
    // Wall seconds of the whole run: the earlier sessions' (from the checkpoint resumed
    // from; the time after its last checkpoint is lost with a killed session) and this.
    double total_wall_seconds() const { return earlier_wall_seconds_ + wall_seconds(); }

    // On --resume: the checkpoint of options().checkpoint_file, checked against the case
    // (CheckpointError otherwise), with a warning when another hfdem wrote it and a
    // "resuming" message; `restored` is the engine it held.
    Checkpoint read_checkpoint(std::unique_ptr<Simulation>& restored);

    // Whether a periodic checkpoint is due at `step` ([checkpoint] interval_steps and
    // interval_wall_s, counted from the last one written).
    bool checkpoint_due(std::int64_t step) const;
    // Writes the engine's state and the scenario's section to options().checkpoint_file
    // (nothing when it is empty), after the health check: a checkpoint never holds a
    // state that failed it.
    void write_checkpoint(const Simulation& simulation, ScenarioSection section);

    // Throws SimulationError with the guard's diagnosis when the state went bad.
    void check_health(const Simulation& simulation) const;
    void set_health_limits(const HealthLimits& limits) { limits_ = limits; }

    // Registers on `loop`, every `period` steps: `report` (the progress line, given the
    // session's wall seconds, when one is due) and the stop-request poll, which
    // interrupts the loop.
    void poll_stop_request(RunLoop& loop, std::function<void(double wall)> report = {},
                           std::int64_t period = stop_poll_steps);

  private:
    const CaseConfig& config_;
    const RunOptions& options_;
    std::string scenario_;
    std::uint64_t fingerprint_ = 0;
    std::chrono::steady_clock::time_point start_;
    std::chrono::steady_clock::time_point last_checkpoint_time_;
    std::int64_t last_checkpoint_step_ = 0; // or the step the session resumed at
    double earlier_wall_seconds_ = 0.0;
    ProgressLine progress_;
    HealthLimits limits_;
};

} // namespace hfdem
