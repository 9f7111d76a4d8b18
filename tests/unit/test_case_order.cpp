// The order of a distributed batch (scenarios/case_order.hpp): the 12 reference cases
// longest expected first, and the estimate's particle count by hand.

#include "scenarios/case_order.hpp"

#include <filesystem>
#include <gtest/gtest.h>
#include <numbers>
#include <string>
#include <vector>

namespace fs = std::filesystem;

TEST(CaseOrder, ReferenceCasesModelBFirstThenTheViscousFluidThenByName) {
    const auto ordered = hfdem::longest_expected_first(
        hfdem::list_cases(fs::path(HFDEM_SOURCE_DIR) / "examples" / "reference"));
    std::vector<std::string> names;
    for (const hfdem::BatchCase& c : ordered)
        names.push_back(c.name);
    EXPECT_EQ(names, (std::vector<std::string>{"B1-high", "B2-high", "B3-high", "B1-low", "B2-low",
                                               "B3-low", "A1-high", "A2-high", "A3-high", "A1-low",
                                               "A2-low", "A3-low"}));
}

TEST(CaseOrder, TheEstimateIsTheNetAreaOverTheMeanDiskArea) {
    // B1-high: 200 x 200 mm less a 20 mm hole; r uniform in [0.5, 1] mm, so
    // E[r^2] = (0.25 + 0.5 + 1) / 3 mm^2 and about 21,650 disks of that area.
    const hfdem::BatchCase c{"B1-high", fs::path(HFDEM_SOURCE_DIR) / "examples" / "reference" /
                                            "B1-high.toml"};
    const hfdem::CaseCostEstimate e = hfdem::estimate_case_cost(c);
    const double area = 200.0 * 200.0 - std::numbers::pi * 10.0 * 10.0;
    EXPECT_NEAR(e.particles, area / (std::numbers::pi * 1.75 / 3.0), 1e-6);
    EXPECT_DOUBLE_EQ(e.viscosity_pa_s, 0.1);
}

TEST(CaseOrder, ACaseThatDoesNotLoadGoesLast) {
    const fs::path dir = fs::path(HFDEM_SOURCE_DIR) / "examples" / "reference";
    const auto ordered = hfdem::longest_expected_first(
        {{"broken", dir / "no-such-case.toml"}, {"A1-low", dir / "A1-low.toml"}});
    ASSERT_EQ(ordered.size(), 2u);
    EXPECT_EQ(ordered[0].name, "A1-low");
    EXPECT_EQ(ordered[1].name, "broken");
    EXPECT_EQ(hfdem::estimate_case_cost(ordered[1]).particles, 0.0);
}
