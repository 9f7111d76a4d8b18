#pragma once

// The run loop every scenario drives (ARCHITECTURE.md, "The run loop"; modelled on
// HOOMD-blue's System::run with its Triggers, updaters and analyzers). The loop owns
// the schedule; a scenario is a recipe that registers actions on it:
//
//   for each step:
//       updaters whose trigger accepts the step about to be taken (servo targets)
//       advance one step (Simulation::step, or a fluid-only step)
//       observers, every step, in the order registered (the event detectors)
//       actions whose trigger accepts the step just taken (rows, snapshots, checks,
//       checkpoints, the stop-request poll, the progress line), in the order registered
//   until an action calls stop() or interrupt()
//
// Triggers are functions of the step count only, so the schedule of everything that
// shapes the results is the same in a run and in its resumed continuation; wall-clock
// conditions (checkpoints every S seconds, the progress line) are looked at inside
// actions that never change the results. The loop itself allocates nothing per step.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace hfdem {

// Whether an action fires at a step: a pure function of the step count.
using StepTrigger = std::function<bool(std::int64_t step)>;

// At origin + k x period for k >= 1 (never for period <= 0).
StepTrigger every_steps(std::int64_t period, std::int64_t origin = 0);
// At every step.
StepTrigger every_step();
// Fires when either fires.
StepTrigger either(StepTrigger a, StepTrigger b);

// How a run of the loop ended.
struct LoopOutcome {
    std::string stop_reason; // the reason given to stop(); empty when interrupted
    int stop_signal = 0;     // the signal that interrupted it (SIGINT, SIGTERM), 0 if none
    bool interrupted() const { return stop_signal != 0; }
};

class RunLoop {
  public:
    using Action = std::function<void()>;

    // `advance` takes one step; `step_count` reads the count the triggers see (the
    // engine's step count, or a phase's fluid-step count), which `advance` raises by one.
    RunLoop(Action advance, std::function<std::int64_t()> step_count);

    // Before the step taken from step count `s` when trigger(s): updaters.
    void before_step(StepTrigger when, Action what);
    // After every step, before the actions: detectors that must see each step.
    void observe(Action what);
    // After the step that brought the count to `s` when trigger(s).
    void after_step(StepTrigger when, Action what);

    // From an action (or an updater): the run ends after this step's actions have run
    // (the first of stop() and interrupt() is kept).
    void stop(std::string reason);
    // From an action: a stop request (the signal's number) ends the run likewise.
    void interrupt(int signal);
    bool stopping() const { return stopping_; }

    // Steps until an action stops it. A loop may be run once.
    LoopOutcome run();

  private:
    struct Scheduled {
        StepTrigger when;
        Action what;
    };
    Action advance_;
    std::function<std::int64_t()> step_count_;
    std::vector<Scheduled> before_;
    std::vector<Action> observers_;
    std::vector<Scheduled> after_;
    bool stopping_ = false;
    LoopOutcome outcome_;
};

} // namespace hfdem
