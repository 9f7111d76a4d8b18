#pragma once

// A tiny UCS case (12 x 24 mm, r 0.5-1.0 mm, mass-scaled) that runs in a second or two:
// for tests of the command line and of the run's guards, not of the physics.

#include <string>

namespace hfdem::test {

inline const std::string tiny_ucs = R"(scenario = "ucs"
[specimen]
outline = "rectangle"
width_mm = 12.0
height_mm = 24.0
radius_min_mm = 0.5
radius_max_mm = 1.0
[time]
density_scaling = 100.0
[loading]
strain_rate_per_s = 3.0
[output]
interval_steps = 100
)";

} // namespace hfdem::test
