#include "scenarios/calibration_updates.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>
#include <string>

namespace hfdem {

namespace {

// The last two points of the history with distinct x, the older first.
std::optional<std::pair<ResponsePoint, ResponsePoint>>
last_two_distinct(const std::vector<ResponsePoint>& history) {
    if (history.size() < 2)
        return std::nullopt;
    const ResponsePoint& last = history.back();
    for (auto it = history.rbegin() + 1; it != history.rend(); ++it)
        if (it->x != last.x)
            return std::pair{*it, last};
    return std::nullopt;
}

void require_history(const std::vector<ResponsePoint>& history, const char* what) {
    if (history.empty())
        throw std::invalid_argument(std::string(what) + ": empty history");
}

} // namespace

double relative_error(double measured, double target) {
    return measured / target - 1.0;
}

bool within_tolerance(double measured, double target, double tolerance) {
    return std::abs(relative_error(measured, target)) <= tolerance;
}

std::optional<double> secant_step(double x0, double f0, double x1, double f1, double target) {
    if (!(std::isfinite(x0) && std::isfinite(f0) && std::isfinite(x1) && std::isfinite(f1) &&
          std::isfinite(target)) ||
        f1 == f0 || x1 == x0)
        return std::nullopt;
    const double x = x1 + (target - f1) * (x1 - x0) / (f1 - f0);
    return std::isfinite(x) ? std::optional(x) : std::nullopt;
}

double scaling_step(double x, double measured, double target) {
    if (!(x > 0.0 && measured > 0.0 && target > 0.0 && std::isfinite(x) &&
          std::isfinite(measured) && std::isfinite(target)))
        throw std::invalid_argument(fmt::format(
            "scaling_step: x = {}, measured = {}, target = {}: expected positive, finite numbers",
            x, measured, target));
    return x * target / measured;
}

double limit_step(double current, double proposed, double max_factor, double lo, double hi) {
    double x = std::clamp(proposed, current / max_factor, current * max_factor);
    return std::clamp(x, lo, hi);
}

double round_significant(double x, int digits) {
    if (x == 0.0 || !std::isfinite(x))
        return x;
    // Through an exact power of ten (an integer >= 1), so that 1.2e8 stays 1.2e8.
    const int exponent =
        static_cast<int>(std::floor(std::log10(std::abs(x)))) - (digits - 1); // of the last digit
    const double power = std::pow(10.0, std::abs(exponent));
    return exponent >= 0 ? std::round(x / power) * power : std::round(x * power) / power;
}

double rising_response_step(const std::vector<ResponsePoint>& history, double target) {
    require_history(history, "rising_response_step");
    const ResponsePoint& last = history.back();
    if (const auto pair = last_two_distinct(history)) {
        const auto& [a, b] = *pair;
        if ((b.f - a.f) / (b.x - a.x) > 0.0)
            if (const auto x = secant_step(a.x, a.f, b.x, b.f, target); x && *x > 0.0)
                return *x;
    }
    return scaling_step(last.x, last.f, target);
}

double relaxed_step(double current, double proposed, const std::vector<ResponsePoint>& history,
                    double target) {
    int overshoots = 0;
    for (std::size_t k = 1; k < history.size(); ++k)
        if ((history[k].f - target) * (history[k - 1].f - target) < 0.0)
            ++overshoots;
    return current + std::pow(0.5, overshoots) * (proposed - current);
}

double lattice_stiffness_ratio_step(double alpha, double nu, double target) {
    if (alpha >= 1.0 || nu <= 0.0)
        return nu < target ? 0.8 * alpha : 1.25 * alpha;
    const double c = nu * (3.0 + alpha) / (1.0 - alpha); // nu = c (1 - a) / (3 + a)
    const double q = target / c;                         // (1 - a) / (3 + a) = q
    return (1.0 - 3.0 * q) / (1.0 + q);
}

double stiffness_ratio_step(const std::vector<ResponsePoint>& history, double target, double lo,
                            double hi) {
    require_history(history, "stiffness_ratio_step");
    const ResponsePoint& last = history.back();
    std::optional<double> next;
    if (const auto pair = last_two_distinct(history)) {
        const auto& [a, b] = *pair;
        if ((b.f - a.f) / (b.x - a.x) < 0.0) // nu falls as alpha rises
            next = secant_step(a.x, a.f, b.x, b.f, target);
    }
    if (!next)
        next = lattice_stiffness_ratio_step(last.x, last.f, target);
    // A step to alpha <= 0 (a target above what the lattice curve reaches) goes to the
    // bound, through the factor-2 limit.
    const double proposed = *next > 0.0 ? *next : lo;
    return limit_step(last.x, proposed, 2.0, lo, hi);
}

double particle_modulus_step(const std::vector<ResponsePoint>& modulus_ratio_history,
                             double next_alpha, double target) {
    require_history(modulus_ratio_history, "particle_modulus_step");
    double g = modulus_ratio_history.back().f;
    if (const auto pair = last_two_distinct(modulus_ratio_history)) {
        const auto& [a, b] = *pair;
        const double line = b.f + (next_alpha - b.x) * (b.f - a.f) / (b.x - a.x);
        if (std::isfinite(line) && line > 0.0)
            g = line;
    }
    return target / g;
}

bool poisson_ratio_unreachable(double alpha, double nu, double target, double tolerance,
                               double alpha_lo, double alpha_hi) {
    const double margin = 1e-9;
    const bool at_lo = alpha <= alpha_lo * (1.0 + margin);
    const bool at_hi = alpha >= alpha_hi * (1.0 - margin);
    return (at_lo && relative_error(nu, target) < -tolerance) ||
           (at_hi && relative_error(nu, target) > tolerance);
}

std::optional<ElasticWindow> pre_crack_window(double low, double high, double first_crack,
                                              double min_high) {
    const double top = std::min(high, first_crack);
    if (!(top >= min_high))
        return std::nullopt;
    return ElasticWindow{std::min(low, 0.5 * top), top};
}

} // namespace hfdem
