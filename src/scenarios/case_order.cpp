#include "scenarios/case_order.hpp"

#include "core/error.hpp"
#include "io/case_config.hpp"

#include <algorithm>
#include <numbers>
#include <tuple>

namespace hfdem {

namespace {

double specimen_area(const SpecimenShape& shape) {
    const double outline = shape.outline == SpecimenShape::Outline::disc
                               ? std::numbers::pi * shape.diameter * shape.diameter / 4.0
                               : shape.width * shape.height;
    return outline - std::numbers::pi * shape.borehole_diameter * shape.borehole_diameter / 4.0;
}

} // namespace

CaseCostEstimate estimate_case_cost(const BatchCase& c) {
    CaseConfig config;
    try {
        config = load_case_file(c.case_file.string());
    } catch (const InputError&) {
        return {};
    }
    const double a = config.packing.radius_min;
    const double b = config.packing.radius_max;
    const double mean_square_radius = (a * a + a * b + b * b) / 3.0; // E[r^2], r uniform in [a, b]
    CaseCostEstimate estimate;
    estimate.particles =
        specimen_area(config.packing.shape) / (std::numbers::pi * mean_square_radius);
    estimate.viscosity_pa_s = config.fluid.fluid.viscosity;
    return estimate;
}

std::vector<BatchCase> longest_expected_first(std::vector<BatchCase> cases) {
    std::vector<std::pair<CaseCostEstimate, BatchCase>> estimated;
    for (BatchCase& c : cases)
        estimated.emplace_back(estimate_case_cost(c), std::move(c));
    std::sort(estimated.begin(), estimated.end(), [](const auto& x, const auto& y) {
        // Descending in the estimates, ascending in the name.
        return std::tie(y.first.particles, y.first.viscosity_pa_s, x.second.name) <
               std::tie(x.first.particles, x.first.viscosity_pa_s, y.second.name);
    });
    std::vector<BatchCase> ordered;
    for (auto& [estimate, c] : estimated)
        ordered.push_back(std::move(c));
    return ordered;
}

} // namespace hfdem
