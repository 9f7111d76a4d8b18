// The progress line (io/progress_line.hpp): the formatting is a pure function; the line
// is rate-limited by wall time, refreshed with '\r' on a terminal, plain lines
// otherwise, and quiet prints nothing.

#include "io/progress_line.hpp"

#include <gtest/gtest.h>
#include <limits>
#include <sstream>
#include <vector>

using namespace hfdem;

namespace {

ProgressStatus injection_status() {
    ProgressStatus st;
    st.phase = "injection";
    st.step = 120000;
    st.time = 0.012;
    st.borehole_pressure = 18.42e6;
    st.peak_pressure = 18.5e6;
    st.cracks_tensile = 3;
    st.cracks_shear = 1;
    st.steps_per_second = 5230.0;
    st.eta_seconds = 125.0;
    st.eta_is_bound = true;
    return st;
}

std::size_t count(const std::string& text, char c) {
    std::size_t n = 0;
    for (const char x : text)
        n += x == c ? 1 : 0;
    return n;
}

} // namespace

TEST(ProgressLine, FormatsEveryFieldItIsGiven) {
    EXPECT_EQ(format_progress("hydrofrac", injection_status()),
              "[hydrofrac] injection | step 120000 | t 12.000 ms | P 18.42 MPa (peak 18.50) | "
              "cracks 3 T / 1 S | 5230 steps/s | ETA <= 2m05s");
}

TEST(ProgressLine, LeavesOutWhatIsNotKnown) {
    ProgressStatus st;
    st.phase = "confinement";
    st.step = 5000;
    st.time = 1.5e-4;
    // No pressure, no cracks, no rate, no ETA: none is printed (never a guess).
    EXPECT_EQ(format_progress("hydrofrac", st), "[hydrofrac] confinement | step 5000 | t 0.150 ms");
    st.eta_seconds = std::numeric_limits<double>::infinity();
    st.steps_per_second = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(format_progress("hydrofrac", st), "[hydrofrac] confinement | step 5000 | t 0.150 ms");
    st.eta_seconds = 42.0;
    st.eta_is_bound = false;
    EXPECT_EQ(format_progress("x", st), "[x] confinement | step 5000 | t 0.150 ms | ETA 42s");
}

TEST(ProgressLine, DurationsRoundToWholeSecondsMinutesOrHours) {
    EXPECT_EQ(format_duration(0.0), "0s");
    EXPECT_EQ(format_duration(9.5), "10s");
    EXPECT_EQ(format_duration(59.4), "59s");
    EXPECT_EQ(format_duration(75.0), "1m15s");
    EXPECT_EQ(format_duration(3599.0), "59m59s");
    EXPECT_EQ(format_duration(3725.0), "1h02m");
    EXPECT_EQ(format_duration(-3.0), "0s");
}

TEST(ProgressLine, QuietPrintsNothing) {
    std::ostringstream out;
    ProgressLine line(&out, "hydrofrac", true, true);
    EXPECT_TRUE(line.quiet());
    EXPECT_FALSE(line.due(0.0));
    line.update(injection_status(), 0.0);
    line.update(injection_status(), 100.0);
    line.message("stopped");
    line.finish();
    EXPECT_EQ(out.str(), "");
}

TEST(ProgressLine, PlainLinesAreRateLimitedAndComputeTheRateAndEta) {
    std::ostringstream out;
    ProgressLine line(&out, "s", false, false, 0.5, 15.0);
    ProgressStatus st;
    st.phase = "p";
    st.step = 1000;
    st.remaining_steps = 20000.0;
    EXPECT_TRUE(line.due(0.0));
    line.update(st, 0.0); // the first call always prints: no rate yet, hence no ETA
    EXPECT_EQ(out.str(), "[s] p | step 1000 | t 0.000 ms\n");
    st.step = 2000;
    EXPECT_FALSE(line.due(14.9));
    line.update(st, 14.9); // not due: nothing
    EXPECT_EQ(count(out.str(), '\n'), 1u);
    st.step = 4000;
    line.update(st, 15.0); // 3000 steps in 15 s: 200 steps/s, 20000 steps left: 100 s
    EXPECT_EQ(out.str(), "[s] p | step 1000 | t 0.000 ms\n"
                         "[s] p | step 4000 | t 0.000 ms | 200 steps/s | ETA 1m40s\n");
    EXPECT_EQ(count(out.str(), '\r'), 0u);
}

// The observer (the Python API's progress callback) gets the statuses of a quiet line
// too, at most once per its interval, with the rate and ETA filled in as a printed line
// would have them.
TEST(ProgressLine, AnObserverGetsStatusesOfAQuietLineOncePerInterval) {
    std::ostringstream out;
    ProgressLine line(&out, "s", false, true);
    std::vector<ProgressStatus> seen;
    line.observe([&](const ProgressStatus& st) { seen.push_back(st); }, 1.0);
    ProgressStatus st;
    st.phase = "p";
    st.step = 1000;
    st.remaining_steps = 9000.0;
    EXPECT_TRUE(line.due(0.0));
    line.update(st, 0.0);
    st.step = 1500;
    EXPECT_FALSE(line.due(0.5));
    line.update(st, 0.5); // within the interval: not observed
    st.step = 2000;
    line.update(st, 1.0); // 1000 steps in 1 s since the last status: 1000/s, ETA 9 s
    ASSERT_EQ(seen.size(), 2u);
    EXPECT_EQ(seen[0].step, 1000);
    EXPECT_EQ(seen[0].steps_per_second, 0.0); // no rate yet
    EXPECT_EQ(seen[1].step, 2000);
    EXPECT_DOUBLE_EQ(seen[1].steps_per_second, 1000.0);
    ASSERT_TRUE(seen[1].eta_seconds.has_value());
    EXPECT_DOUBLE_EQ(*seen[1].eta_seconds, 9.0);
    EXPECT_EQ(out.str(), ""); // quiet: nothing printed
}

TEST(ProgressLine, TerminalRefreshesOneLineAndEndsItBeforeAMessage) {
    std::ostringstream out;
    ProgressLine line(&out, "s", true, false, 0.5, 15.0);
    ProgressStatus first;
    first.phase = "injection";
    first.step = 10;
    first.borehole_pressure = 1e6;
    line.update(first, 0.0);
    ProgressStatus st;
    st.phase = "p";
    st.step = 13;
    line.update(st, 0.2); // not due yet
    line.update(st, 0.6); // 3 steps in 0.6 s
    // The second line (40 characters) pads over the longer first one (49).
    std::string expected = "\r[s] injection | step 10 | t 0.000 ms | P 1.00 MPa";
    expected.append("\r[s] p | step 13 | t 0.000 ms | 5 steps/s");
    expected.append(9, ' ');
    EXPECT_EQ(out.str(), expected);
    line.message("done");
    const std::string text = out.str();
    EXPECT_EQ(text.substr(text.size() - 10), "\n[s] done\n");
    line.finish(); // nothing open: nothing more
    EXPECT_EQ(count(out.str(), '\n'), 2u);
}

TEST(ProgressLine, TheScenariosOwnDetailFollowsTheTime) {
    ProgressStatus st;
    st.phase = "loading";
    st.step = 7;
    st.time = 2e-3;
    st.detail = "strain 0.1000 % | stress 12.00 MPa (peak 12.00)";
    st.cracks_tensile = 0;
    st.cracks_shear = 2;
    EXPECT_EQ(format_progress("ucs", st), "[ucs] loading | step 7 | t 2.000 ms | strain 0.1000 % | "
                                          "stress 12.00 MPa (peak 12.00) | cracks 0 T / 2 S");
}
