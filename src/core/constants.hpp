#pragma once

namespace hfdem {
inline constexpr double pi = 3.14159265358979323846;
// Unit conversions applied once, when a case file is loaded.
inline constexpr double mm = 1e-3;
inline constexpr double mpa = 1e6;
inline constexpr double gpa = 1e9;
inline constexpr double mpa_s = 1e-3; // mPa s -> Pa s
} // namespace hfdem
