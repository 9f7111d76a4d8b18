#include "scenarios/run_loop.hpp"

#include <utility>

namespace hfdem {

StepTrigger every_steps(std::int64_t period, std::int64_t origin) {
    if (period <= 0)
        return [](std::int64_t) { return false; };
    return [period, origin](std::int64_t step) {
        return step > origin && (step - origin) % period == 0;
    };
}

StepTrigger every_step() {
    return [](std::int64_t) { return true; };
}

StepTrigger either(StepTrigger a, StepTrigger b) {
    return [a = std::move(a), b = std::move(b)](std::int64_t step) { return a(step) || b(step); };
}

RunLoop::RunLoop(Action advance, std::function<std::int64_t()> step_count)
    : advance_(std::move(advance)), step_count_(std::move(step_count)) {}

void RunLoop::before_step(StepTrigger when, Action what) {
    before_.push_back({std::move(when), std::move(what)});
}

void RunLoop::observe(Action what) {
    observers_.push_back(std::move(what));
}

void RunLoop::after_step(StepTrigger when, Action what) {
    after_.push_back({std::move(when), std::move(what)});
}

void RunLoop::stop(std::string reason) {
    if (!stopping_)
        outcome_.stop_reason = std::move(reason);
    stopping_ = true;
}

void RunLoop::interrupt(int signal) {
    if (!stopping_)
        outcome_.stop_signal = signal;
    stopping_ = true;
}

LoopOutcome RunLoop::run() {
    while (!stopping_) {
        const std::int64_t before = step_count_();
        for (const Scheduled& s : before_)
            if (s.when(before))
                s.what();
        advance_();
        const std::int64_t after = step_count_();
        for (const Action& observer : observers_)
            observer();
        for (const Scheduled& s : after_)
            if (s.when(after))
                s.what();
    }
    return outcome_;
}

} // namespace hfdem
