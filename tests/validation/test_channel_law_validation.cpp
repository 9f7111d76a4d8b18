// The default closure stress sigma_0 of the channel law (E15, F0 = sigma_0 D t) against
// its derivation in docs/fluid-model.md: the mean normal stress F / (D t) a contact
// carries when the packing of model A or B sits at the reference mean stress 7.5 MPa.

#include "core/constants.hpp"
#include "fluid/channel_law.hpp"
#include "packing/packing.hpp"

#include <cmath>
#include <cstddef>
#include <gtest/gtest.h>
#include <vector>

using namespace hfdem;

namespace {

// sum over touching pairs of r_i r_j, by a cell grid (cells of 2 r_max).
double sum_of_radius_products(const Packing& packing, double r_max, double extent,
                              double tolerance) {
    const double cell = 2.0 * r_max;
    const int cells = static_cast<int>(extent / cell) + 2;
    std::vector<std::vector<int>> grid(static_cast<std::size_t>(cells * cells));
    const auto cell_of = [&](std::size_t i) {
        return std::pair<int, int>{static_cast<int>(packing.centres[i].x / cell),
                                   static_cast<int>(packing.centres[i].y / cell)};
    };
    for (std::size_t i = 0; i < packing.radii.size(); ++i) {
        const auto [cx, cy] = cell_of(i);
        grid[static_cast<std::size_t>(cy * cells + cx)].push_back(static_cast<int>(i));
    }
    double sum = 0.0;
    for (std::size_t i = 0; i < packing.radii.size(); ++i) {
        const auto [cx, cy] = cell_of(i);
        for (int y = cy - 1; y <= cy + 1; ++y) {
            for (int x = cx - 1; x <= cx + 1; ++x) {
                if (x < 0 || y < 0 || x >= cells || y >= cells) {
                    continue;
                }
                for (int j : grid[static_cast<std::size_t>(y * cells + x)]) {
                    const auto u = static_cast<std::size_t>(j);
                    if (u <= i) {
                        continue;
                    }
                    const Vec2 d = packing.centres[u] - packing.centres[i];
                    const double gap =
                        std::sqrt(d.x * d.x + d.y * d.y) - packing.radii[i] - packing.radii[u];
                    if (gap < tolerance) {
                        sum += packing.radii[i] * packing.radii[u];
                    }
                }
            }
        }
    }
    return sum;
}

} // namespace

TEST(ChannelLawValidation, ClosureStressIsTheMeanContactStressAtReferenceConfinement) {
    // p = (1 / (2 A t)) sum F L with F = sigma_c D t and D L = 4 r_i r_j (E1, E2): an equal
    // contact stress sigma_c gives sigma_c = p A / (2 sum r_i r_j). At p = 7.5 MPa (10 and
    // 5 MPa) the mean contact force of either model must lie within 10 % of F0 =
    // sigma_0 D t (measured: 0.91 F0 for A, 1.09 F0 for B), so w is near w0 / 2.
    const double p_ref = 0.5 * (10e6 + 5e6);
    const double sigma_0 = ChannelLawParameters{}.closure_stress;
    for (const double r_max : {2.5e-3, 1.0e-3}) { // model A, model B
        PackingParameters params;
        params.shape.width = 0.2;
        params.shape.height = 0.2;
        params.shape.borehole_diameter = 0.02;
        params.radius_min = 0.5e-3;
        params.radius_max = r_max;
        params.seed = 1;
        const Packing packing = pack_specimen(params);
        const double area = 0.2 * 0.2 - pi * 0.01 * 0.01;
        const double sigma_c =
            p_ref * area /
            (2.0 * sum_of_radius_products(packing, r_max, 0.2, params.contact_tolerance));
        EXPECT_NEAR(sigma_c / sigma_0, 1.0, 0.1) << "r_max " << r_max << " sigma_c " << sigma_c;
    }
}
