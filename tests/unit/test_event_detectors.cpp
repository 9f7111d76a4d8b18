// The event detectors of docs/long-runs.md (analysis/peak_tracker.hpp, crack_events.hpp,
// settling.hpp, steady_flow.hpp and FluidAtBoundary in fluid_front.hpp), fed hand-made
// series: no run, no subprocess. Each detector is plain data, so the tests also read its
// fields after each sample.

#include "../support/flow_lattice.hpp"
#include "analysis/crack_events.hpp"
#include "analysis/fluid_front.hpp"
#include "analysis/peak_tracker.hpp"
#include "analysis/settling.hpp"
#include "analysis/steady_flow.hpp"
#include "fracture/crack.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <gtest/gtest.h>
#include <vector>

using namespace hfdem;

namespace {

Crack crack_at(Vec2 position, CrackMode mode = CrackMode::tensile) {
    Crack c;
    c.position = position;
    c.mode = mode;
    return c;
}

std::int64_t count_mode(const CrackCatalogue& cracks, CrackMode mode) {
    return std::count_if(cracks.begin(), cracks.end(),
                         [mode](const Crack& c) { return c.mode == mode; });
}

} // namespace

// ---------------------------------------------------------------------------------------
// PeakTracker

// The running maximum of a borehole-pressure series: a rise, a plateau, a fall and a
// second, lower bump. Rule: only a sample strictly above the peak moves it, so the peak
// is the FIRST time the maximum was reached (the plateau keeps step 3), and a later bump
// below the maximum never moves it; observe() returns true exactly for a new peak.
TEST(PeakTrackerDetector, KeepsTheFirstTimeOfTheMaximum) {
    struct Sample {
        double pressure;
        bool new_peak;
        double peak;
        std::int64_t peak_step;
    };
    // Step k at time 0.5 k s; pressures in MPa.
    const std::vector<Sample> series = {
        {1.0, true, 1.0, 1},  // rise
        {4.0, true, 4.0, 2},  //
        {9.0, true, 9.0, 3},  // the maximum, first reached at step 3
        {9.0, false, 9.0, 3}, // plateau: equal is not a new peak
        {9.0, false, 9.0, 3}, //
        {6.0, false, 9.0, 3}, // fall
        {2.0, false, 9.0, 3}, //
        {5.0, false, 9.0, 3}, // second, lower bump
        {7.0, false, 9.0, 3}, //
        {3.0, false, 9.0, 3}, //
    };
    PeakTracker peak = PeakTracker::starting_at(0.0, 0, 0.0);
    EXPECT_EQ(peak.value, 0.0);
    EXPECT_EQ(peak.step, 0);
    EXPECT_EQ(peak.time, 0.0);
    for (std::size_t k = 0; k < series.size(); ++k) {
        const auto step = static_cast<std::int64_t>(k + 1);
        const double time = 0.5 * static_cast<double>(step);
        SCOPED_TRACE(testing::Message() << "step " << step);
        EXPECT_EQ(peak.observe(series[k].pressure, step, time), series[k].new_peak);
        EXPECT_EQ(peak.value, series[k].peak);
        EXPECT_EQ(peak.step, series[k].peak_step);
        EXPECT_EQ(peak.time, 0.5 * static_cast<double>(series[k].peak_step));
    }
}

// The tracker's state is the three plain fields it was started with: starting_at() is a
// first sample, and a later sample below it is not a peak.
TEST(PeakTrackerDetector, StartsAtAFirstSample) {
    PeakTracker peak = PeakTracker::starting_at(3.0, 7, 1.25);
    EXPECT_EQ(peak.value, 3.0);
    EXPECT_EQ(peak.step, 7);
    EXPECT_EQ(peak.time, 1.25);
    EXPECT_FALSE(peak.observe(2.0, 8, 1.5));
    EXPECT_FALSE(peak.observe(3.0, 9, 1.75));
    EXPECT_EQ(peak.step, 7);
    EXPECT_TRUE(peak.observe(3.5, 10, 2.0));
    EXPECT_EQ(peak.step, 10);
    EXPECT_EQ(peak.time, 2.0);
}

// The hydrofrac's breakdown stop (spec section 10): the pressure has fallen below
// fraction x peak. Rules: only samples taken after the peak's time count (a low sample
// before or at the peak time is the rise, not a fall); the comparison is strict, so a
// sample exactly at fraction x peak has not fallen below it.
TEST(PeakTrackerDetector, FellBelowPeakOnlyAfterThePeakAndStrictlyBelow) {
    const PeakTracker peak = PeakTracker::starting_at(8.0, 3, 1.5); // fraction 0.5: 4.0
    // Before the peak's time: never, however low.
    EXPECT_FALSE(fell_below_peak(peak, 0.0, 0.0, 0.5));
    EXPECT_FALSE(fell_below_peak(peak, 1.0, 1.0, 0.5));
    // At the peak's time itself: not after it.
    EXPECT_FALSE(fell_below_peak(peak, 1.0, 1.5, 0.5));
    // After it: above, exactly at (strict <) and below fraction x peak.
    EXPECT_FALSE(fell_below_peak(peak, 6.0, 2.0, 0.5));
    EXPECT_FALSE(fell_below_peak(peak, 4.0, 2.0, 0.5));
    EXPECT_TRUE(fell_below_peak(peak, std::nextafter(4.0, 0.0), 2.0, 0.5));
    EXPECT_TRUE(fell_below_peak(peak, 0.0, 2.0, 0.5));
    // Other fractions scale the threshold: 0.25 x 8 = 2.
    EXPECT_FALSE(fell_below_peak(peak, 3.0, 2.0, 0.25));
    EXPECT_FALSE(fell_below_peak(peak, 2.0, 2.0, 0.25));
    EXPECT_TRUE(fell_below_peak(peak, 1.0, 2.0, 0.25));
}

// A peak that is not positive (no pressure built up, or a negative quantity) has no fall:
// otherwise "below fraction x peak" would hold for every sample below a zero peak, and for
// a negative peak fraction x peak lies ABOVE the peak.
TEST(PeakTrackerDetector, FellBelowPeakNeverForAZeroOrNegativePeak) {
    const PeakTracker zero; // never saw a positive sample
    EXPECT_EQ(zero.value, 0.0);
    EXPECT_FALSE(fell_below_peak(zero, -1.0, 10.0, 0.5));
    EXPECT_FALSE(fell_below_peak(zero, -1e9, 10.0, 0.5));
    const PeakTracker negative = PeakTracker::starting_at(-2.0, 0, 0.0);
    EXPECT_FALSE(fell_below_peak(negative, -5.0, 1.0, 0.5)); // -5 < 0.5 x -2 = -1
    EXPECT_FALSE(fell_below_peak(negative, -1e9, 1.0, 0.5));
}

// ---------------------------------------------------------------------------------------
// CrackCounts

// Bookkeeping: the catalogue only grows, and the detector reads it from where it stopped;
// after every observe() its tensile and shear counts equal a direct count of the whole
// catalogue (nothing counted twice, nothing missed), also when a call sees no new crack.
TEST(CrackCountsDetector, IncrementalCountsEqualADirectCount) {
    const Vec2 origin{0.0, 0.0};
    const std::vector<std::vector<CrackMode>> batches = {
        {CrackMode::tensile, CrackMode::tensile, CrackMode::shear},
        {},
        {CrackMode::shear},
        {CrackMode::shear, CrackMode::tensile, CrackMode::shear, CrackMode::tensile,
         CrackMode::tensile},
        {},
        {CrackMode::tensile},
    };
    CrackCatalogue cracks;
    CrackCounts counts;
    counts.observe(cracks); // the empty catalogue
    EXPECT_EQ(counts.tensile, 0);
    EXPECT_EQ(counts.shear, 0);
    for (std::size_t b = 0; b < batches.size(); ++b) {
        SCOPED_TRACE(testing::Message() << "batch " << b);
        for (const CrackMode mode : batches[b])
            cracks.push_back(crack_at(origin, mode));
        counts.observe(cracks);
        EXPECT_EQ(counts.tensile, count_mode(cracks, CrackMode::tensile));
        EXPECT_EQ(counts.shear, count_mode(cracks, CrackMode::shear));
        EXPECT_EQ(counts.counted(), cracks.size());
    }
    EXPECT_EQ(counts.tensile, 6);
    EXPECT_EQ(counts.shear, 4);
}

// ---------------------------------------------------------------------------------------
// FirstCrack

// The first crack after injection starts: the 3 cracks of the catalogue before then do
// not count. Rule: true once, at the first call that sees a crack past catalogue_start,
// recording that crack's catalogue index (the first new one, not the last); later calls
// are false and leave the index alone.
TEST(FirstCrackDetector, FirstCrackPastTheCatalogueStartOnce) {
    CrackCatalogue cracks(3, crack_at({0.0, 0.0}));
    FirstCrack first{3, std::nullopt};
    EXPECT_FALSE(first.observe(cracks)); // only the cracks before injection
    EXPECT_FALSE(first.index.has_value());
    cracks.push_back(crack_at({1.0, 0.0}));
    cracks.push_back(crack_at({2.0, 0.0}));
    EXPECT_TRUE(first.observe(cracks)); // 5 cracks: two new ones
    ASSERT_TRUE(first.index.has_value());
    EXPECT_EQ(*first.index, 3u);
    EXPECT_FALSE(first.observe(cracks));
    cracks.push_back(crack_at({3.0, 0.0}));
    EXPECT_FALSE(first.observe(cracks));
    EXPECT_EQ(*first.index, 3u);
}

// ---------------------------------------------------------------------------------------
// CrackNearEdge

namespace {

constexpr double side = 40e-3;    // the 40 x 40 mm specimen outline, m
constexpr double distance = 1e-3; // 1 mm
constexpr double inside = 0.5e-3; // 0.5 mm from a side: near
const Vec2 centre{side / 2, side / 2};

CrackNearEdge outline() {
    return {side, side, distance, 0, std::nullopt};
}

} // namespace

// The "crack reached the edge" stop: a crack closer than 1 mm to any of the four sides of
// the outline is near the edge, one at the centre is not. Each side on its own.
TEST(CrackNearEdgeDetector, EachSideOfTheOutline) {
    const std::vector<Vec2> near = {
        {inside, side / 2},        // left
        {side - inside, side / 2}, // right
        {side / 2, inside},        // bottom
        {side / 2, side - inside}, // top
    };
    for (const Vec2& p : near) {
        SCOPED_TRACE(testing::Message() << "crack at (" << p.x << ", " << p.y << ")");
        CrackNearEdge edge = outline();
        EXPECT_FALSE(edge.near_edge(centre));
        EXPECT_TRUE(edge.near_edge(p));
        const CrackCatalogue cracks = {crack_at(centre), crack_at(p)};
        EXPECT_TRUE(edge.observe(cracks));
        ASSERT_TRUE(edge.index.has_value());
        EXPECT_EQ(*edge.index, 1u);
        EXPECT_EQ(edge.checked, 2u);
    }
}

// Rule: "within distance" is strict, so a crack exactly `distance` from a side (the
// bound computed as the detector does, width - distance) is not near; the first crack
// that is near afterwards is the one recorded, once; later near cracks give false.
TEST(CrackNearEdgeDetector, ExactlyAtTheDistanceIsNotNear) {
    CrackNearEdge edge = outline();
    CrackCatalogue cracks = {
        crack_at({distance, side / 2}), crack_at({side - distance, side / 2}),
        crack_at({side / 2, distance}), crack_at({side / 2, side - distance}),
        crack_at({distance, distance}), // a corner, at the distance from two sides
    };
    EXPECT_FALSE(edge.observe(cracks));
    EXPECT_FALSE(edge.index.has_value());
    EXPECT_EQ(edge.checked, cracks.size());
    cracks.push_back(crack_at({side - inside, side / 2}));
    cracks.push_back(crack_at({inside, side / 2}));
    EXPECT_TRUE(edge.observe(cracks));
    EXPECT_EQ(edge.index, std::optional<std::size_t>(5));
    cracks.push_back(crack_at({side / 2, inside}));
    EXPECT_FALSE(edge.observe(cracks));
    EXPECT_EQ(edge.index, std::optional<std::size_t>(5));
    EXPECT_EQ(edge.checked, cracks.size());
}

// Bookkeeping over several calls: each call looks only at the cracks added since the last
// one. When one call adds several cracks of which the second is the first near one, the
// recorded index is that crack's, not the first or the last of the call.
TEST(CrackNearEdgeDetector, FirstNearCrackAcrossSeveralCalls) {
    CrackNearEdge edge = outline();
    CrackCatalogue cracks;
    EXPECT_FALSE(edge.observe(cracks)); // empty
    cracks.push_back(crack_at(centre));
    EXPECT_FALSE(edge.observe(cracks));
    EXPECT_EQ(edge.checked, 1u);
    cracks.push_back(crack_at({10e-3, 10e-3}));
    cracks.push_back(crack_at({30e-3, 25e-3}));
    EXPECT_FALSE(edge.observe(cracks));
    EXPECT_EQ(edge.checked, 3u);
    // One call adds four cracks: not near, near (index 4), near, not near.
    cracks.push_back(crack_at({15e-3, 20e-3}));
    cracks.push_back(crack_at({side / 2, side - inside}));
    cracks.push_back(crack_at({inside, inside}));
    cracks.push_back(crack_at(centre));
    EXPECT_TRUE(edge.observe(cracks));
    EXPECT_EQ(edge.index, std::optional<std::size_t>(4));
    EXPECT_EQ(edge.checked, cracks.size());
    // Later calls: false, the index unchanged, even with more near cracks.
    cracks.push_back(crack_at({side - inside, inside}));
    EXPECT_FALSE(edge.observe(cracks));
    EXPECT_FALSE(edge.observe(cracks));
    EXPECT_EQ(edge.index, std::optional<std::size_t>(4));
}

// ---------------------------------------------------------------------------------------
// ConfinementEquilibrium

// Spec section 6: equilibrium needs checks_in_a_row CONSECUTIVE passing checks (every wall
// within tolerance of its target and the kinetic energy small against the walls' work). A
// failed check, of either criterion, restarts the count; the detector turns true exactly
// at the check that completes the run.
TEST(ConfinementEquilibriumDetector, ConsecutivePassesRestartAfterAFailure) {
    ConfinementEquilibrium eq; // tolerance 0.01, kinetic 1e-3, 5 in a row
    ASSERT_EQ(eq.checks_in_a_row, 5);
    struct Check {
        double error, kinetic;
        std::int64_t in_a_row;
    };
    const std::vector<Check> checks = {
        {0.5, 0.1, 0},    // far from equilibrium
        {0.005, 1e-4, 1}, // pass
        {0.002, 5e-4, 2}, // pass
        {0.003, 2e-4, 3}, // pass
        {0.02, 1e-4, 0},  // a wall out of tolerance: restart
        {0.001, 1e-4, 1}, //
        {0.001, 1e-4, 2}, //
        {0.001, 1e-4, 3}, //
        {0.001, 1e-4, 4}, //
        {0.001, 2e-3, 0}, // too much kinetic energy: restart
        {0.001, 1e-4, 1}, //
        {0.004, 1e-4, 2}, //
        {0.001, 9e-4, 3}, //
        {0.009, 1e-4, 4}, //
    };
    for (std::size_t k = 0; k < checks.size(); ++k) {
        SCOPED_TRACE(testing::Message() << "check " << k);
        EXPECT_FALSE(eq.observe(checks[k].error, checks[k].kinetic));
        EXPECT_EQ(eq.in_a_row, checks[k].in_a_row);
    }
    EXPECT_TRUE(eq.observe(0.001, 1e-4)); // the fifth pass in a row
    EXPECT_EQ(eq.in_a_row, 5);
}

// The tolerances are inclusive (<=): a wall error exactly at `tolerance` and a kinetic
// ratio exactly at kinetic_fraction pass; the next double above either fails.
TEST(ConfinementEquilibriumDetector, BoundaryValuesEqualToTheTolerancesPass) {
    ConfinementEquilibrium eq{0.25, 0.125, 3, 0};
    EXPECT_FALSE(eq.observe(0.25, 0.125));
    EXPECT_FALSE(eq.observe(0.25, 0.125));
    EXPECT_TRUE(eq.observe(0.25, 0.125));
    EXPECT_EQ(eq.in_a_row, 3);

    ConfinementEquilibrium one{0.25, 0.125, 1, 0};
    EXPECT_TRUE(one.observe(0.25, 0.125));
    EXPECT_FALSE(one.observe(std::nextafter(0.25, 1.0), 0.125));
    EXPECT_EQ(one.in_a_row, 0);
    EXPECT_FALSE(one.observe(0.25, std::nextafter(0.125, 1.0)));
    EXPECT_TRUE(one.observe(0.0, 0.0));
}

// ---------------------------------------------------------------------------------------
// KineticSettling

// The skeleton settles when its kinetic energy has decayed to fraction x its peak so far.
// Rules: before min_checks checks it is never settled, even below the fraction (the early
// low energies before the skeleton has moved); from min_checks on, the first check with
// energy <= fraction x peak (inclusive) is settled; the peak is the running maximum.
TEST(KineticSettlingDetector, SettledFromMinChecksOnBelowTheFractionOfThePeak) {
    KineticSettling settle{0.25, 5, 0.0, 0}; // 0.25 x peak
    struct Check {
        double energy;
        bool settled;
        double peak;
    };
    const std::vector<Check> checks = {
        {1.0, false, 1.0}, // rising
        {4.0, false, 4.0}, //
        {8.0, false, 8.0}, // the peak
        {1.0, false, 8.0}, // check 4: below 0.25 x 8 = 2, but before min_checks
        {3.0, false, 8.0}, // check 5: above 2
        {2.5, false, 8.0}, // check 6: above 2
        {2.0, true, 8.0},  // check 7: exactly 2 (<=)
        {1.0, true, 8.0},  // still settled
    };
    for (std::size_t k = 0; k < checks.size(); ++k) {
        SCOPED_TRACE(testing::Message() << "check " << k + 1);
        EXPECT_EQ(settle.observe(checks[k].energy), checks[k].settled);
        EXPECT_EQ(settle.peak_energy, checks[k].peak);
        EXPECT_EQ(settle.checks, static_cast<std::int64_t>(k + 1));
    }
}

// The min_checks-th check itself counts: energies already low there give true at that
// check, not one later; and every check before it is false.
TEST(KineticSettlingDetector, TrueAtTheMinChecksThCheckWhenAlreadyLow) {
    KineticSettling settle{0.25, 5, 0.0, 0};
    EXPECT_FALSE(settle.observe(8.0));
    EXPECT_FALSE(settle.observe(1.0));
    EXPECT_FALSE(settle.observe(0.5));
    EXPECT_FALSE(settle.observe(0.25));
    EXPECT_TRUE(settle.observe(0.125)); // check 5
}

// ---------------------------------------------------------------------------------------
// SteadyFlow

// The permeability test's steady state (spec section 12): the inflow is positive, equals
// the outflow (mass balance) and no longer changes (no transient), both differences
// within tolerance x |Q_in|. An inflow converging to the outflow turns steady only when
// both hold; equality at the band's edge is within it.
TEST(SteadyFlowDetector, SteadyWhenInflowEqualsOutflowAndNoLongerChanges) {
    SteadyFlow flow{0.25, 0.0}; // band 0.25 x Q_in
    // Converging: (Q_in, Q_out).
    EXPECT_FALSE(flow.observe(16.0, 2.0)); // far apart; Q_in changed from 0
    EXPECT_FALSE(flow.observe(8.0, 4.0));  // |Q_in - Q_out| = 4 > 2
    EXPECT_FALSE(flow.observe(4.0, 3.5));  // balanced within 1, but Q_in moved by 4
    EXPECT_TRUE(flow.observe(4.0, 3.0));   // |4 - 3| = 1 = band, |4 - 4| = 0
    EXPECT_EQ(flow.previous_inflow, 4.0);
    EXPECT_TRUE(flow.observe(5.0, 4.0)); // |5 - 4| = 1 <= 1.25, |5 - 4| = 1 <= 1.25
    // Balanced but still changing: not steady.
    EXPECT_FALSE(flow.observe(7.0, 7.0)); // |7 - 5| = 2 > 1.75
    // Not changing but unbalanced: not steady.
    EXPECT_FALSE(flow.observe(7.0, 5.0)); // |7 - 5| = 2 > 1.75
    EXPECT_TRUE(flow.observe(7.0, 7.0));
    // Just outside the band on either difference.
    SteadyFlow edge{0.25, 4.0};
    EXPECT_FALSE(edge.observe(4.0, std::nextafter(3.0, 0.0)));
    SteadyFlow moved{0.25, std::nextafter(5.0, 6.0)};
    EXPECT_FALSE(moved.observe(4.0, 4.0));
}

// No inflow means no flow through the specimen, not a steady state: a zero inflow (with
// zero outflow, unchanged) is never steady, nor is a negative one.
TEST(SteadyFlowDetector, ZeroOrNegativeInflowIsNeverSteady) {
    SteadyFlow flow{1e-4, 0.0};
    for (int k = 0; k < 3; ++k)
        EXPECT_FALSE(flow.observe(0.0, 0.0));
    for (int k = 0; k < 3; ++k)
        EXPECT_FALSE(flow.observe(-1.0, -1.0));
    EXPECT_FALSE(flow.observe(1.0, 1.0)); // changed from -1
    EXPECT_TRUE(flow.observe(1.0, 1.0));
    EXPECT_FALSE(flow.observe(0.0, 0.0)); // back to zero
}

// ---------------------------------------------------------------------------------------
// FluidAtBoundary

// The fluid front (spec section 10): the first step at which the borehole's saturated
// cluster reaches a specimen side, with the time and the borehole pressure then. On the
// 3 x 3 lattice with the centre as the borehole: false while the cluster stays inside
// (nothing saturated, the centre alone, a corner that touches it only at a vertex), true
// once when a saturated edge square joins it to a side, then false with the recorded
// step, time and pressure kept.
TEST(FluidAtBoundaryDetector, RecordsTheFirstStepTheClusterReachesASide) {
    test::FlowLattice g;
    ASSERT_EQ(g.network.domain_count(), 9);
    const std::int32_t borehole = g.domain_at(1.5, 1.5);
    ASSERT_GE(borehole, 0);
    FluidAtBoundary front;
    EXPECT_FALSE(front.step.has_value());

    EXPECT_FALSE(front.observe(g.network, g.inventory, borehole, 10, 0.1, 1e6));
    g.saturate(1.5, 1.5); // the borehole: interior, no channel to a side
    EXPECT_FALSE(front.observe(g.network, g.inventory, borehole, 20, 0.2, 2e6));
    g.saturate(0.5, 0.5); // a corner square: only a vertex in common with the centre
    EXPECT_FALSE(front.observe(g.network, g.inventory, borehole, 30, 0.3, 3e6));
    EXPECT_FALSE(front.step.has_value());
    EXPECT_EQ(front.time, 0.0);
    EXPECT_EQ(front.borehole_pressure, 0.0);

    g.saturate(2.5, 1.5); // the right edge square: a channel to the centre and to a side
    EXPECT_TRUE(front.observe(g.network, g.inventory, borehole, 40, 0.4, 4e6));
    EXPECT_EQ(front.step, std::optional<std::int64_t>(40));
    EXPECT_EQ(front.time, 0.4);
    EXPECT_EQ(front.borehole_pressure, 4e6);

    // Afterwards: false, and the first arrival is kept, even as the cluster grows.
    EXPECT_FALSE(front.observe(g.network, g.inventory, borehole, 50, 0.5, 5e6));
    g.saturate(1.5, 0.5);
    EXPECT_FALSE(front.observe(g.network, g.inventory, borehole, 60, 0.6, 6e6));
    EXPECT_EQ(front.step, std::optional<std::int64_t>(40));
    EXPECT_EQ(front.time, 0.4);
    EXPECT_EQ(front.borehole_pressure, 4e6);
}
