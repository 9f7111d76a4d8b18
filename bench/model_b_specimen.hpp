#pragma once

// The model-B reference specimen of the benchmarks: 200 x 200 mm, a 20 mm borehole,
// r 0.5-1.0 mm, E_p 84 GPa, alpha 0.7, the Table 1 bond strengths
// (spec/reference-cases.md).
#include "io/case_config.hpp"

#include <stdexcept>
#include <string>
#include <string_view>

namespace hfdem::bench {

inline CaseConfig model_b_specimen() {
    CaseConfig config;
    config.packing.shape.outline = SpecimenShape::Outline::rectangle;
    config.packing.shape.width = 0.2;
    config.packing.shape.height = 0.2;
    config.packing.shape.borehole_diameter = 0.02;
    config.packing.radius_min = 0.5e-3;
    config.packing.radius_max = 1.0e-3;
    config.rock.young_modulus = 84e9;
    config.rock.stiffness_ratio = 0.7;
    config.rock.tensile_strength = 21e6;
    config.rock.shear_strength = 249e6;
    return config;
}

// The dashpot scheme a benchmark's command line names (the names of [damping] scheme);
// the default scheme when `name` is null.
inline DashpotScheme dashpot_scheme_argument(const char* name) {
    if (name == nullptr)
        return DampingParameters{}.scheme;
    for (const auto& [known, scheme] : dashpot_scheme_names)
        if (std::string_view(known) == name)
            return scheme;
    throw std::invalid_argument(std::string("unknown dashpot scheme '") + name +
                                "': expected semi_implicit, lagged or pairwise_implicit");
}

} // namespace hfdem::bench
