// The breakdown's row of timeseries.csv (scenarios/hydrofrac_report.hpp): added in step
// order between the output intervals' samples, and not twice when an interval ends on it.
#include "scenarios/hydrofrac_report.hpp"

#include <cstdint>
#include <gtest/gtest.h>
#include <vector>

namespace {

std::vector<std::int64_t> steps(const std::vector<hfdem::HydrofracSample>& samples) {
    std::vector<std::int64_t> out;
    for (const auto& s : samples)
        out.push_back(s.step);
    return out;
}

hfdem::HydrofracSample at(std::int64_t step, double pressure) {
    hfdem::HydrofracSample s;
    s.step = step;
    s.borehole_pressure = pressure;
    return s;
}

} // namespace

TEST(HydrofracSamples, ThePeakRowGoesBetweenTheIntervalsRows) {
    std::vector<hfdem::HydrofracSample> samples{at(0, 0.0), at(100, 1.0), at(200, 0.5)};
    hfdem::add_sample_in_step_order(samples, at(137, 2.0));
    EXPECT_EQ(steps(samples), (std::vector<std::int64_t>{0, 100, 137, 200}));
    EXPECT_EQ(samples[2].borehole_pressure, 2.0);
}

TEST(HydrofracSamples, APeakAfterTheLastIntervalGoesLast) {
    std::vector<hfdem::HydrofracSample> samples{at(0, 0.0), at(100, 1.0)};
    hfdem::add_sample_in_step_order(samples, at(150, 2.0));
    EXPECT_EQ(steps(samples), (std::vector<std::int64_t>{0, 100, 150}));
}

TEST(HydrofracSamples, APeakOnAnIntervalsEndIsNotWrittenTwice) {
    std::vector<hfdem::HydrofracSample> samples{at(0, 0.0), at(100, 1.0), at(200, 0.5)};
    hfdem::add_sample_in_step_order(samples, at(100, 1.0));
    EXPECT_EQ(steps(samples), (std::vector<std::int64_t>{0, 100, 200}));
}
