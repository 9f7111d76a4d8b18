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

// The dashpots a benchmark's command line names: a [damping] scheme, optionally with a
// pairwise_implicit sweep after a slash ("pairwise_implicit/forward"); the defaults when
// `name` is null.
inline DampingParameters damping_argument(const char* name) {
    DampingParameters damping;
    if (name == nullptr)
        return damping;
    const std::string_view text(name);
    const std::string_view scheme_name = text.substr(0, text.find('/'));
    const std::string_view sweep_name =
        text.find('/') == std::string_view::npos ? "" : text.substr(text.find('/') + 1);
    bool known_scheme = false, known_sweep = sweep_name.empty();
    for (const auto& [known, scheme] : dashpot_scheme_names)
        if (std::string_view(known) == scheme_name) {
            damping.scheme = scheme;
            known_scheme = true;
        }
    for (const auto& [known, sweep] : dashpot_sweep_names)
        if (std::string_view(known) == sweep_name) {
            damping.sweep = sweep;
            known_sweep = true;
        }
    if (!known_scheme || !known_sweep)
        throw std::invalid_argument(std::string("unknown dashpots '") + name +
                                    "': expected semi_implicit, lagged or pairwise_implicit, "
                                    "the last optionally /symmetric or /forward");
    return damping;
}

} // namespace hfdem::bench
