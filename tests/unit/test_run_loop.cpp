// The run loop (scenarios/run_loop.hpp) on hand-made loops: no Simulation, the step a
// counter that `advance` raises by one, every call recorded as an event. The triggers
// (every_steps, either), the order within a step (updaters, advance, observers,
// actions), stop() and interrupt() from an action, a schedule being a pure function of
// the step count (what makes a resumed run bit-identical) and RunSession's stop-request
// poll. confine_specimen and schedule_confinement need a Simulation: covered elsewhere.

#include "io/case_config.hpp"
#include "scenarios/run_loop.hpp"
#include "scenarios/run_session.hpp"
#include "scenarios/scenario_result.hpp"

#include <algorithm>
#include <cstdint>
#include <gtest/gtest.h>
#include <set>
#include <string>
#include <vector>

using namespace hfdem;

namespace {

// A loop's step count and what happened, in order.
struct Record {
    std::int64_t count = 0;
    std::vector<std::string> events;

    void add(const std::string& what) { events.push_back(what + "@" + std::to_string(count)); }
    RunLoop::Action note(const std::string& what) {
        return [this, what] { add(what); };
    }
};

// A loop on `record`: advance raises the count by one and records "advance@<new count>".
RunLoop make_loop(Record& record) {
    return RunLoop(
        [&record] {
            ++record.count;
            record.add("advance");
        },
        [&record] { return record.count; });
}

// Stops `loop` once the count is `end`.
void stop_at(RunLoop& loop, std::int64_t end) {
    loop.after_step([end](std::int64_t s) { return s == end; }, [&loop] { loop.stop("end"); });
}

// The steps in [lo, hi] at which `trigger` fires.
std::set<std::int64_t> firing(const StepTrigger& trigger, std::int64_t lo, std::int64_t hi) {
    std::set<std::int64_t> steps;
    for (std::int64_t s = lo; s <= hi; ++s)
        if (trigger(s))
            steps.insert(s);
    return steps;
}

} // namespace

TEST(RunLoopTriggers, EveryStepsFiresAtOriginPlusWholePeriodsOnly) {
    // Origin 0, period 3: 3, 6, 9, ... (not at the origin itself, nothing before it).
    EXPECT_EQ(firing(every_steps(3), -12, 20), (std::set<std::int64_t>{3, 6, 9, 12, 15, 18}));
    // Origin 10, period 4: 14, 18, 22; not 10, not 6 or 2 (congruent, but before the origin).
    EXPECT_EQ(firing(every_steps(4, 10), -10, 25), (std::set<std::int64_t>{14, 18, 22}));
    // Period 1 from origin 5: every step after it.
    EXPECT_EQ(firing(every_steps(1, 5), 0, 9), (std::set<std::int64_t>{6, 7, 8, 9}));
    // A negative origin: -7 + 5k for k >= 1.
    EXPECT_EQ(firing(every_steps(5, -7), -20, 10), (std::set<std::int64_t>{-2, 3, 8}));
}

TEST(RunLoopTriggers, EveryStepsNeverFiresForANonPositivePeriod) {
    for (const std::int64_t period : {0, -1, -5})
        for (const std::int64_t origin : {0, 3, -4})
            EXPECT_TRUE(firing(every_steps(period, origin), -50, 50).empty())
                << "period " << period << ", origin " << origin;
}

TEST(RunLoopTriggers, EveryStepFiresAlways) {
    EXPECT_EQ(firing(every_step(), -2, 3), (std::set<std::int64_t>{-2, -1, 0, 1, 2, 3}));
}

TEST(RunLoopTriggers, EitherFiresWhenEitherDoes) {
    // Multiples of 4 from 0 (4, 8, 12, 16, 20) and 1 + multiples of 6 (7, 13, 19).
    EXPECT_EQ(firing(either(every_steps(4), every_steps(6, 1)), 0, 20),
              (std::set<std::int64_t>{4, 7, 8, 12, 13, 16, 19, 20}));
    // Both at once counts once; a never-firing side changes nothing.
    EXPECT_EQ(firing(either(every_steps(2), every_steps(4)), 0, 8),
              (std::set<std::int64_t>{2, 4, 6, 8}));
    EXPECT_EQ(firing(either(every_steps(0), every_steps(3)), 0, 9),
              (std::set<std::int64_t>{3, 6, 9}));
    EXPECT_TRUE(firing(either(every_steps(0), every_steps(-2)), -9, 9).empty());
}

TEST(RunLoop, OrdersUpdatersAdvanceObserversThenActionsWithinAStep) {
    Record r;
    std::vector<std::int64_t> updater_saw;
    std::vector<std::int64_t> action_saw;
    RunLoop loop = make_loop(r);
    // Registered out of the loop's order, to show the order is the loop's, not theirs.
    loop.after_step(
        [&action_saw](std::int64_t s) {
            action_saw.push_back(s);
            return true;
        },
        r.note("act1"));
    loop.observe(r.note("obs1"));
    loop.before_step(
        [&updater_saw](std::int64_t s) {
            updater_saw.push_back(s);
            return s % 2 == 0;
        },
        r.note("upd1"));
    loop.after_step(every_steps(2), r.note("act2"));
    loop.observe(r.note("obs2"));
    loop.before_step(every_step(), r.note("upd2"));
    stop_at(loop, 3);

    const LoopOutcome outcome = loop.run();

    // The events carry the count when they ran: an updater the count before the step, an
    // observer or an action the count after it.
    const std::vector<std::string> expected = {
        "upd1@0", "upd2@0",    "advance@1", "obs1@1", "obs2@1", "act1@1", // step 0 -> 1
        "upd2@1", "advance@2", "obs1@2",    "obs2@2", "act1@2", "act2@2", // step 1 -> 2
        "upd1@2", "upd2@2",    "advance@3", "obs1@3", "obs2@3", "act1@3", // step 2 -> 3
    };
    EXPECT_EQ(r.events, expected);
    // The updaters' trigger is asked with the count before each step, the actions' with
    // the count after it.
    EXPECT_EQ(updater_saw, (std::vector<std::int64_t>{0, 1, 2}));
    EXPECT_EQ(action_saw, (std::vector<std::int64_t>{1, 2, 3}));
    EXPECT_EQ(outcome.stop_reason, "end");
    EXPECT_FALSE(outcome.interrupted());
}

TEST(RunLoop, StopFromAnActionEndsTheRunAfterThatStepsActionsAndTheFirstReasonWins) {
    Record r;
    RunLoop loop = make_loop(r);
    loop.observe(r.note("obs"));
    loop.after_step(every_step(), r.note("act1"));
    loop.after_step(every_steps(3), [&] {
        r.add("stop-first");
        loop.stop("first");
    });
    loop.after_step(every_step(), [&] {
        r.add("act3");
        if (loop.stopping())
            loop.stop("second"); // too late: the first reason is kept
    });
    loop.after_step(every_step(), r.note("act4"));

    const LoopOutcome outcome = loop.run();

    const std::vector<std::string> expected = {
        "advance@1", "obs@1",        "act1@1", "act3@1", "act4@1",    "advance@2",
        "obs@2",     "act1@2",       "act3@2", "act4@2", "advance@3", "obs@3",
        "act1@3",    "stop-first@3", "act3@3", "act4@3", // no step 4
    };
    EXPECT_EQ(r.events, expected);
    EXPECT_EQ(r.count, 3);
    EXPECT_TRUE(loop.stopping());
    EXPECT_EQ(outcome.stop_reason, "first");
    EXPECT_EQ(outcome.stop_signal, 0);
    EXPECT_FALSE(outcome.interrupted());
}

TEST(RunLoop, InterruptFromAnActionEndsTheRunLikewiseAndTheFirstSignalWins) {
    Record r;
    RunLoop loop = make_loop(r);
    loop.after_step(every_steps(2), [&] {
        r.add("interrupt-2");
        loop.interrupt(2);
    });
    loop.after_step(every_step(), [&] {
        r.add("act2");
        if (loop.stopping()) {
            loop.interrupt(15); // too late: the first signal is kept
            loop.stop("late");  // and the first way of stopping
        }
    });

    const LoopOutcome outcome = loop.run();

    const std::vector<std::string> expected = {"advance@1", "act2@1", "advance@2", "interrupt-2@2",
                                               "act2@2"};
    EXPECT_EQ(r.events, expected);
    EXPECT_EQ(outcome.stop_signal, 2);
    EXPECT_TRUE(outcome.interrupted());
    // No reason: the loop gives none for an interruption (a scenario words its own from
    // the signal), and the stop() that came after it is ignored.
    EXPECT_EQ(outcome.stop_reason, "");
}

TEST(RunLoop, AnInterruptAfterAStopKeepsTheStopAndNoSignal) {
    Record r;
    RunLoop loop = make_loop(r);
    loop.after_step(every_steps(4), [&] { loop.stop("done"); });
    loop.after_step(every_steps(4), [&] { loop.interrupt(15); });

    const LoopOutcome outcome = loop.run();

    EXPECT_EQ(r.count, 4);
    EXPECT_EQ(outcome.stop_reason, "done");
    EXPECT_EQ(outcome.stop_signal, 0);
    EXPECT_FALSE(outcome.interrupted());
}

// A schedule is a pure function of the step count: a loop run for N steps and stopped,
// then a fresh loop started from count N with the same triggers (the same origins),
// together take exactly the actions, at exactly the steps, of one loop run for 2N steps.
// This is what makes a run resumed from a checkpoint bit-identical to an uninterrupted
// one: nothing that shapes the results depends on when the session started.
TEST(RunLoop, ARunStoppedAndContinuedFromItsCountMatchesOneUninterruptedRun) {
    // The same recipe every time: updaters, an observer and actions on triggers with
    // several periods and origins, some of which fire at N itself (N = 60: 3, 4, 5, 6,
    // 10 divide it; 7 does not).
    const auto schedule = [](RunLoop& loop, Record& r) {
        loop.before_step(every_steps(5), r.note("servo5"));
        loop.before_step(every_steps(7, 2), r.note("servo7+2"));
        loop.observe(r.note("detector"));
        loop.after_step(every_steps(3), r.note("row3"));
        loop.after_step(every_steps(10, 4), r.note("snapshot10+4"));
        loop.after_step(either(every_steps(4), every_steps(6, 1)), r.note("check4|6+1"));
        loop.after_step(every_steps(5), r.note("checkpoint5"));
        loop.after_step(every_steps(0), r.note("never"));
    };
    constexpr std::int64_t n = 60;

    Record whole;
    RunLoop uninterrupted = make_loop(whole);
    schedule(uninterrupted, whole);
    stop_at(uninterrupted, 2 * n);
    uninterrupted.run();
    ASSERT_EQ(whole.count, 2 * n);

    Record first;
    RunLoop before_the_stop = make_loop(first);
    schedule(before_the_stop, first);
    stop_at(before_the_stop, n);
    before_the_stop.run();
    ASSERT_EQ(first.count, n);

    Record second;
    second.count = n; // the count the checkpoint held
    RunLoop resumed = make_loop(second);
    schedule(resumed, second);
    stop_at(resumed, 2 * n);
    resumed.run();
    ASSERT_EQ(second.count, 2 * n);

    std::vector<std::string> joined = first.events;
    joined.insert(joined.end(), second.events.begin(), second.events.end());
    EXPECT_EQ(joined, whole.events);

    // The updaters due at the count N run in the resumed loop (before the step from N),
    // the actions due at N in the first one: each once.
    const auto has = [](const Record& r, const std::string& event) {
        return std::count(r.events.begin(), r.events.end(), event);
    };
    EXPECT_EQ(has(first, "servo5@60"), 0);
    EXPECT_EQ(has(second, "servo5@60"), 1);
    EXPECT_EQ(has(first, "checkpoint5@60"), 1);
    EXPECT_EQ(has(second, "checkpoint5@60"), 0);
    EXPECT_EQ(has(whole, "never@60"), 0);
}

TEST(RunSessionStopPoll, InterruptsAtTheFirstPollAtOrAfterTheRequest) {
    const CaseConfig config;
    RunOptions options;
    options.quiet = true;
    Record r;
    std::vector<std::int64_t> asked_at;
    // No stop request before step 600, SIGTERM's number (15) from then on.
    options.stop_signal = [&r, &asked_at] {
        asked_at.push_back(r.count);
        return r.count < 600 ? 0 : 15;
    };
    RunSession session(config, options, "run-loop-test");
    RunLoop loop([&r] { ++r.count; }, [&r] { return r.count; });
    session.poll_stop_request(loop);
    // A guard against a poll that never stops the loop.
    loop.after_step([](std::int64_t s) { return s >= 100000; }, [&loop] { loop.stop("runaway"); });

    const LoopOutcome outcome = loop.run();

    // Polled every stop_poll_steps = 256 steps: 256, 512 (before the request), 768 (the
    // first multiple of 256 at or after 600).
    ASSERT_EQ(stop_poll_steps, 256);
    EXPECT_EQ(asked_at, (std::vector<std::int64_t>{256, 512, 768}));
    EXPECT_EQ(r.count, 768);
    EXPECT_TRUE(outcome.interrupted());
    EXPECT_EQ(outcome.stop_signal, 15);
    EXPECT_EQ(outcome.stop_reason, "");
}
