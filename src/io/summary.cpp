#include "io/summary.hpp"

#include <cmath>
#include <utility>

namespace hfdem {

void Summary::quantity(std::string_view name, double si_value, ReportUnit unit) {
    quantity(name, std::optional<double>(si_value), unit);
}

void Summary::quantity(std::string_view name, std::optional<double> si_value, ReportUnit unit) {
    if (si_value && std::isfinite(*si_value))
        json_[std::string(name).append(unit.suffix)] = *si_value / unit.si_value;
    else
        json_[std::string(name).append(unit.suffix)] = nullptr;
}

void Summary::value(std::string_view key, nlohmann::ordered_json v) {
    json_[std::string(key)] = std::move(v);
}

} // namespace hfdem
