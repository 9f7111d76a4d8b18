#pragma once

// Tiny cases that run in a second or two. The UCS and Brazilian cases (12 x 24 mm and a
// 14 mm disc, r 0.5-1.0 mm, mass-scaled) are for tests of the command line, the run's
// guards and the figures, not of the physics.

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

// The Brazilian counterpart of tiny_ucs: a 14 mm disc, r 0.5-1.0 mm, mass-scaled.
inline const std::string tiny_brazilian = R"(scenario = "brazilian"
[specimen]
outline = "disc"
diameter_mm = 14.0
radius_min_mm = 0.5
radius_max_mm = 1.0
[time]
density_scaling = 100.0
[loading]
strain_rate_per_s = 3.0
[output]
interval_steps = 100
)";

// The specimen of the tiny hydrofrac cases: size x size mm, r 0.5-1.0 mm, a 6 mm
// borehole, the model B rock, masses scaled by 100 (the top-level keys, [specimen],
// [rock] and [time]); each test appends its own [output], [fluid], [confinement] and
// [injection] tables.
inline std::string tiny_hydrofrac_specimen(double size_mm, int seed) {
    const std::string size = std::to_string(size_mm);
    return R"(scenario = "hydrofrac"
title = "tiny hydrofrac"
[specimen]
outline = "rectangle"
width_mm = )" +
           size + "\nheight_mm = " + size + R"(
borehole_diameter_mm = 6.0
radius_min_mm = 0.5
radius_max_mm = 1.0
seed = )" + std::to_string(seed) +
           R"(
[rock]
young_modulus_gpa = 84
stiffness_ratio = 0.7
tensile_strength_mpa = 21
shear_strength_mpa = 249
[time]
density_scaling = 100.0
)";
}

// A tiny hydrofrac case for the batch machinery (about 250 particles at 24 mm, a second
// or two): the tiny specimen, confined to 10 / 5 MPa, R = 2e4 MPa/s, with the extra
// lines `injection` and `fluid` in its [injection] and [fluid] tables (its max_time_s,
// its viscosity). For the batch, not for the physics.
inline std::string tiny_batch_case(int seed, double size_mm = 24.0,
                                   const std::string& injection = "",
                                   const std::string& fluid = "") {
    return tiny_hydrofrac_specimen(size_mm, seed) + R"([output]
interval_steps = 200
[fluid]
zero_load_aperture_m = 5.775e-7
)" + fluid +
           R"([confinement]
stress_x_mpa = 10.0
stress_y_mpa = 5.0
ramp_steps = 3000
[injection]
pressurizing_rate_mpa_s = 20000.0
)" + injection;
}

} // namespace hfdem::test
