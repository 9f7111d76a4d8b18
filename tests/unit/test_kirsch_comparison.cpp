// The Kirsch comparison of a stress map (analysis/kirsch_comparison.hpp) and the stress
// map's CSV text (io/table_writers.hpp), on hand-made maps.

#include "analysis/kirsch_comparison.hpp"
#include "io/table_writers.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <numbers>

using namespace hfdem;

namespace {

const KirschProblem problem{{0.05, 0.05}, 0.01, 10e6, 5e6};

// The Cartesian tensor with the polar components (sr, st) at angle theta.
StressTensor cartesian(PolarStress p, double theta) {
    const double c = std::cos(theta), s = std::sin(theta);
    return {p.r * c * c + p.t * s * s, p.r * s * s + p.t * c * c, (p.r - p.t) * s * c};
}

// A 1 mm map over 100 x 100 mm holding Kirsch exactly (plus `offset_r` on sigma_r)
// outside the hole, invalid inside it.
StressMap kirsch_map(double offset_r) {
    StressMap m;
    m.grid = {{0.0, 0.0}, 1e-3, 101, 101};
    for (std::int32_t iy = 0; iy < m.grid.ny; ++iy)
        for (std::int32_t ix = 0; ix < m.grid.nx; ++ix) {
            const Vec2 d = m.grid.point(ix, iy) - problem.centre;
            const double r = norm(d), theta = std::atan2(d.y, d.x);
            StressMapPoint p;
            if (r >= problem.hole_radius) {
                PolarStress k = kirsch_stress(problem, r, theta);
                k.r += offset_r;
                p.valid = true;
                p.particles = 1;
                p.stress = cartesian(k, theta);
                p.principal = principal_stresses(p.stress);
            }
            m.points.push_back(p);
        }
    return m;
}

} // namespace

TEST(KirschComparison, HoleWallValuesAreTheTextbookOnes) {
    // At r = a: sigma_r = 0; sigma_theta = 3 S_y - S_x on the x axis, 3 S_x - S_y on y.
    const PolarStress x = kirsch_stress(problem, 0.01, 0.0);
    const PolarStress y = kirsch_stress(problem, 0.01, 0.5 * std::numbers::pi);
    EXPECT_NEAR(x.r, 0.0, 1e-6);
    EXPECT_NEAR(x.t, 5e6, 1e-6);
    EXPECT_NEAR(y.r, 0.0, 1e-6);
    EXPECT_NEAR(y.t, 25e6, 1e-6);
    // Far away: the far field (sigma_r = S_x on the x axis).
    EXPECT_NEAR(kirsch_stress(problem, 1e3, 0.0).r, 10e6, 1.0);
    // Polar components of a Cartesian tensor invert `cartesian`.
    const PolarStress back = polar_components(cartesian({3e6, 7e6}, 0.3), 0.3);
    EXPECT_NEAR(back.r, 3e6, 1e-6);
    EXPECT_NEAR(back.t, 7e6, 1e-6);
}

TEST(KirschComparison, ExactMapHasNoErrorAndAnOffsetShowsInTheRms) {
    const KirschComparison exact = compare_with_kirsch(kirsch_map(0.0), problem);
    ASSERT_EQ(exact.sectors.size(), 6u); // 2, 3, 4 a on the x and y axes
    EXPECT_EQ(exact.values, 12);
    EXPECT_NEAR(exact.rms_error, 0.0, 1e-6);
    for (const KirschSector& s : exact.sectors) {
        EXPECT_GT(s.points, 40);
        EXPECT_EQ(s.invalid_points, 0);
    }
    // +1 MPa on sigma_r everywhere: six sectors off by 1 MPa in sigma_r, none in
    // sigma_theta: rms = sqrt(6 / 12) MPa.
    const KirschComparison off = compare_with_kirsch(kirsch_map(1e6), problem);
    EXPECT_NEAR(off.rms_error, 1e6 * std::sqrt(0.5), 1e-3);
}

TEST(KirschComparison, InvalidPointsAreCountedAndLeftOut) {
    StressMap m = kirsch_map(0.0);
    KirschSectors one;
    one.radii = {2.0};
    // Blank everything at 2 a on the x axis (right of the hole, x > 60 mm).
    for (std::int32_t iy = 0; iy < m.grid.ny; ++iy)
        for (std::int32_t ix = 61; ix < m.grid.nx; ++ix)
            m.points[m.index(ix, iy)] = StressMapPoint{};
    const KirschComparison c = compare_with_kirsch(m, problem, one);
    ASSERT_EQ(c.sectors.size(), 2u);
    EXPECT_GT(c.sectors[0].invalid_points, 0); // x axis: the right half is blank
    EXPECT_GT(c.sectors[0].points, 0);         // the left half is not
    EXPECT_EQ(c.sectors[1].invalid_points, 0);
    EXPECT_EQ(c.values, 4);
    EXPECT_NEAR(c.rms_error, 0.0, 1e-6);
    // Nothing valid at all: no value, NaN.
    for (auto& p : m.points)
        p = StressMapPoint{};
    const KirschComparison none = compare_with_kirsch(m, problem, one);
    EXPECT_EQ(none.values, 0);
    EXPECT_TRUE(std::isnan(none.rms_error));
}

TEST(StressMapCsv, RowByRowXFastestInvalidPointsBlank) {
    StressMap m;
    m.grid = {{0.0, 0.0}, 2e-3, 2, 2};
    m.points.resize(4);
    for (std::size_t k = 0; k < 4; ++k) {
        m.points[k].valid = k != 2;
        m.points[k].principal = {(10.0 + static_cast<double>(k)) * 1e6, 1.5e6, 0.0};
    }
    EXPECT_EQ(stress_map_csv(m), "x_mm,y_mm,sigma_1_mpa,sigma_2_mpa,valid\n"
                                 "0,0,10,1.5,1\n"
                                 "2,0,11,1.5,1\n"
                                 "0,2,,,0\n"
                                 "2,2,13,1.5,1\n");
}
