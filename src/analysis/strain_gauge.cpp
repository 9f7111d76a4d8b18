#include "analysis/strain_gauge.hpp"

#include <cstddef>

namespace hfdem {

std::vector<std::int32_t> particles_in_box(std::span<const Vec2> position, Vec2 lo, Vec2 hi) {
    std::vector<std::int32_t> ids;
    for (std::size_t k = 0; k < position.size(); ++k)
        if (position[k].x >= lo.x && position[k].x <= hi.x && position[k].y >= lo.y &&
            position[k].y <= hi.y)
            ids.push_back(static_cast<std::int32_t>(k));
    return ids;
}

GaugeStrain gauge_strain(std::span<const Vec2> reference, std::span<const Vec2> current) {
    GaugeStrain strain;
    const std::size_t n = reference.size();
    if (n < 3 || current.size() != n)
        return strain;
    // Centred coordinates and displacements: the fit's u0 drops out.
    Vec2 centre, mean_u;
    for (std::size_t k = 0; k < n; ++k) {
        centre += reference[k];
        mean_u += current[k] - reference[k];
    }
    centre = (1.0 / static_cast<double>(n)) * centre;
    mean_u = (1.0 / static_cast<double>(n)) * mean_u;
    // Normal equations G S = B, S = sum dX dX^T, B = sum du dX^T.
    double sxx = 0.0, sxy = 0.0, syy = 0.0;
    double bxx = 0.0, bxy = 0.0, byx = 0.0, byy = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
        const Vec2 d = reference[k] - centre;
        const Vec2 u = current[k] - reference[k] - mean_u;
        sxx += d.x * d.x;
        sxy += d.x * d.y;
        syy += d.y * d.y;
        bxx += u.x * d.x;
        bxy += u.x * d.y;
        byx += u.y * d.x;
        byy += u.y * d.y;
    }
    const double det = sxx * syy - sxy * sxy;
    if (!(det > 1e-12 * (sxx + syy) * (sxx + syy)))
        return strain; // collinear points: no plane fit
    // G = B S^-1, S^-1 = [syy, -sxy; -sxy, sxx] / det.
    const double gxx = (bxx * syy - bxy * sxy) / det;
    const double gxy = (bxy * sxx - bxx * sxy) / det;
    const double gyx = (byx * syy - byy * sxy) / det;
    const double gyy = (byy * sxx - byx * sxy) / det;
    strain.xx = gxx;
    strain.yy = gyy;
    strain.xy = 0.5 * (gxy + gyx);
    strain.valid = true;
    return strain;
}

} // namespace hfdem
