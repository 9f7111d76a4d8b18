#pragma once

// A run's summary (summary.json) built from SI values: each quantity is set in SI with
// its unit from the unit table below, and converted once, here, to the unit its key
// names (the key is the quantity's name followed by the unit's suffix). A recipe never
// divides by mpa or mm itself.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

namespace hfdem {

// A unit of the report: the suffix of its keys and the SI value of one of it.
struct ReportUnit {
    std::string_view suffix; // appended to the quantity's name: "_mpa"; "" for a pure number
    double si_value;         // one of the unit in SI: 1e6 for MPa
};

namespace unit {
inline constexpr ReportUnit none{"", 1.0};
inline constexpr ReportUnit percent{"_percent", 1.0}; // given in percent already
inline constexpr ReportUnit metre{"_m", 1.0};
inline constexpr ReportUnit mm{"_mm", 1e-3};
inline constexpr ReportUnit mm2{"_mm2", 1e-3 * 1e-3};
inline constexpr ReportUnit m2{"_m2", 1.0};
inline constexpr ReportUnit m3{"_m3", 1.0};
inline constexpr ReportUnit m3_per_s{"_m3_s", 1.0};
inline constexpr ReportUnit second{"_s", 1.0};
inline constexpr ReportUnit per_second{"_per_s", 1.0};
inline constexpr ReportUnit mpa{"_mpa", 1e6};
inline constexpr ReportUnit gpa{"_gpa", 1e9};
inline constexpr ReportUnit mpa_per_s{"_mpa_s", 1e6};
inline constexpr ReportUnit pa_s{"_pa_s", 1.0};
inline constexpr ReportUnit newton{"_n", 1.0};
inline constexpr ReportUnit joule{"_j", 1.0};
inline constexpr ReportUnit degree{"_deg", 1.0};
} // namespace unit

class Summary {
  public:
    // "name" + unit.suffix = si_value / unit.si_value; a non-finite value is written as
    // null, never as NaN.
    void quantity(std::string_view name, double si_value, ReportUnit unit);
    // Likewise, or null when the quantity is not known (no crack, fluid never at the
    // boundary).
    void quantity(std::string_view name, std::optional<double> si_value, ReportUnit unit);
    // A value without a unit (a count, a name, a flag, a list): under `key` as it is.
    void value(std::string_view key, nlohmann::ordered_json v);
    nlohmann::ordered_json& json() { return json_; }
    const nlohmann::ordered_json& json() const { return json_; }

  private:
    nlohmann::ordered_json json_ = nlohmann::ordered_json::object();
};

} // namespace hfdem
