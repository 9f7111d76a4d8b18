#include "analysis/kirsch_comparison.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hfdem {

PolarStress kirsch_stress(const KirschProblem& problem, double r, double theta) {
    const double a = problem.hole_radius;
    const double q = a * a / (r * r);
    const double mean = 0.5 * (problem.stress_x + problem.stress_y);
    const double dev = 0.5 * (problem.stress_x - problem.stress_y);
    const double c = std::cos(2.0 * theta);
    return {mean * (1.0 - q) + dev * (1.0 - 4.0 * q + 3.0 * q * q) * c,
            mean * (1.0 + q) - dev * (1.0 + 3.0 * q * q) * c};
}

PolarStress polar_components(const StressTensor& s, double theta) {
    const double c = std::cos(theta), n = std::sin(theta);
    return {s.sxx * c * c + s.syy * n * n + 2.0 * s.sxy * n * c,
            s.sxx * n * n + s.syy * c * c - 2.0 * s.sxy * n * c};
}

KirschComparison compare_with_kirsch(const StressMap& map, const KirschProblem& problem,
                                     const KirschSectors& sectors) {
    KirschComparison out;
    const double a = problem.hole_radius;
    double sum_squares = 0.0;
    for (const double radii : sectors.radii) {
        for (const bool y_axis : {false, true}) {
            KirschSector sector;
            sector.radius_factor = radii;
            sector.y_axis = y_axis;
            for (std::int32_t iy = 0; iy < map.grid.ny; ++iy)
                for (std::int32_t ix = 0; ix < map.grid.nx; ++ix) {
                    const Vec2 d = map.grid.point(ix, iy) - problem.centre;
                    const double r = norm(d), theta = std::atan2(d.y, d.x);
                    // Angle to the axis, either side: |sin| or |cos| of theta.
                    const double off = std::asin(
                        std::min(1.0, std::abs(y_axis ? std::cos(theta) : std::sin(theta))));
                    if (std::abs(r - radii * a) > sectors.radial_half_width * a ||
                        off > sectors.half_angle)
                        continue;
                    const StressMapPoint& p = map.at(ix, iy);
                    if (!p.valid) {
                        ++sector.invalid_points;
                        continue;
                    }
                    const PolarStress s = polar_components(p.stress, theta);
                    const PolarStress k = kirsch_stress(problem, r, theta);
                    sector.map.r += s.r;
                    sector.map.t += s.t;
                    sector.kirsch.r += k.r;
                    sector.kirsch.t += k.t;
                    ++sector.points;
                }
            if (sector.points > 0) {
                const double n = sector.points;
                sector.map.r /= n;
                sector.map.t /= n;
                sector.kirsch.r /= n;
                sector.kirsch.t /= n;
                const double dr = sector.map.r - sector.kirsch.r;
                const double dt = sector.map.t - sector.kirsch.t;
                sum_squares += dr * dr + dt * dt;
                out.values += 2;
            }
            out.sectors.push_back(sector);
        }
    }
    out.rms_error = out.values > 0 ? std::sqrt(sum_squares / out.values)
                                   : std::numeric_limits<double>::quiet_NaN();
    return out;
}

} // namespace hfdem
