// The particle strain gauge (analysis/strain_gauge.hpp): a uniformly strained lattice
// gives exactly the imposed strains, and so the imposed Poisson's ratio.
#include "analysis/strain_gauge.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <vector>

using namespace hfdem;

namespace {
// A triangular lattice of spacing a, n x m sites, from the origin.
std::vector<Vec2> triangular_lattice(int n, int m, double a) {
    std::vector<Vec2> x;
    for (int row = 0; row < m; ++row)
        for (int col = 0; col < n; ++col)
            x.push_back({a * (col + 0.5 * (row % 2)), a * std::sqrt(3.0) / 2.0 * row});
    return x;
}

// X -> X + u0 + G X with G = strain + a rigid rotation w.
std::vector<Vec2> deformed(const std::vector<Vec2>& reference, double exx, double eyy, double exy,
                           double w, Vec2 u0) {
    std::vector<Vec2> x;
    for (const Vec2& p : reference)
        x.push_back(
            {p.x + u0.x + exx * p.x + (exy - w) * p.y, p.y + u0.y + (exy + w) * p.x + eyy * p.y});
    return x;
}
} // namespace

TEST(StrainGauge, UniformlyStrainedLatticeGivesTheImposedRatio) {
    const std::vector<Vec2> reference = triangular_lattice(12, 20, 2e-3);
    // Uniaxial compression of 1e-4 along y, lateral expansion nu x that, a small shear,
    // a rigid rotation and a translation (which the gauge must ignore).
    const double axial = 1e-4, nu = 0.25;
    const auto now = deformed(reference, nu * axial, -axial, 3e-6, 2e-5, {1e-4, -3e-4});
    const GaugeStrain g = gauge_strain(reference, now);
    ASSERT_TRUE(g.valid);
    EXPECT_NEAR(g.xx, nu * axial, 1e-15);
    EXPECT_NEAR(g.yy, -axial, 1e-15);
    EXPECT_NEAR(g.xy, 3e-6, 1e-15);
    EXPECT_NEAR(g.xx / -g.yy, nu, 1e-10);
}

TEST(StrainGauge, FluctuationsAboutTheAffineFieldAverageOut) {
    // An alternating displacement along y (+d, -d on neighbouring sites of each row) sums
    // to zero over each row: the fit returns the affine xx, and yy to far better than the
    // fluctuation's own strain scale d / a = 1e-5 (a little leaks through the rows'
    // offset into yy, most into xy).
    const std::vector<Vec2> reference = triangular_lattice(12, 12, 1e-3);
    auto now = deformed(reference, 2e-5, -1e-4, 0.0, 0.0, {});
    for (std::size_t k = 0; k < now.size(); ++k)
        now[k].y += (k % 2 == 0 ? 1.0 : -1.0) * 1e-8;
    const GaugeStrain g = gauge_strain(reference, now);
    ASSERT_TRUE(g.valid);
    EXPECT_NEAR(g.xx, 2e-5, 1e-12);
    EXPECT_NEAR(g.yy, -1e-4, 1e-8);
}

TEST(StrainGauge, NeedsThreePointsNotOnOneLine) {
    const std::vector<Vec2> two = {{0.0, 0.0}, {1.0, 0.0}};
    EXPECT_FALSE(gauge_strain(two, two).valid);
    const std::vector<Vec2> line = {{0.0, 0.0}, {1.0, 1.0}, {2.0, 2.0}, {3.0, 3.0}};
    EXPECT_FALSE(gauge_strain(line, line).valid);
    const std::vector<Vec2> triangle = {{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}};
    EXPECT_TRUE(gauge_strain(triangle, triangle).valid);
    EXPECT_FALSE(gauge_strain(triangle, two).valid); // sizes differ
}

TEST(StrainGauge, ParticlesInBoxIncludeTheBounds) {
    const std::vector<Vec2> x = {{0.0, 0.0}, {1.0, 1.0}, {2.0, 0.5}, {1.0, 3.0}};
    const std::vector<std::int32_t> ids = particles_in_box(x, {0.0, 0.0}, {2.0, 1.0});
    EXPECT_EQ(ids, (std::vector<std::int32_t>{0, 1, 2}));
}
