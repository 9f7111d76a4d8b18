#include "io/table_writers.hpp"

#include "core/constants.hpp"

#include <fmt/format.h>
#include <iterator>

namespace hfdem {

std::string particles_csv(const Particles& p) {
    std::string out = "id,x_mm,y_mm,radius_mm,vx_m_s,vy_m_s,rotation_rad,spin_rad_s\n";
    auto it = std::back_inserter(out);
    for (std::size_t k = 0; k < p.size(); ++k)
        fmt::format_to(it, "{},{:.9g},{:.9g},{:.9g},{:.6g},{:.6g},{:.6g},{:.6g}\n", k,
                       p.position[k].x / mm, p.position[k].y / mm, p.radius[k] / mm,
                       p.velocity[k].x, p.velocity[k].y, p.rotation[k], p.spin[k]);
    return out;
}

std::string bonds_csv(const Bonds& bonds, std::span<const BondStress> stresses) {
    std::string out = "id,i,j,intact,width_mm,rest_distance_mm,normal_force_n,shear_force_n,"
                      "moment_n_m,normal_stress_mpa,shear_stress_mpa\n";
    auto it = std::back_inserter(out);
    for (std::size_t k = 0; k < bonds.size(); ++k) {
        const Bond& b = bonds[k];
        const BondStress& s = stresses[k];
        fmt::format_to(it, "{},{},{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.6g},{:.6g}\n", k, b.i,
                       b.j, b.intact ? 1 : 0, b.width / mm, b.rest_distance / mm, b.normal_force,
                       b.shear_force, b.moment, s.normal / mpa, s.shear / mpa);
    }
    return out;
}

std::string cracks_csv(const CrackCatalogue& cracks, std::optional<double> injection_time) {
    std::string out = injection_time ? "id,step,time_s,time_since_injection_s," : "id,step,time_s,";
    out += "x_mm,y_mm,orientation_deg,length_mm,mode,criterion,normal_stress_mpa,"
           "shear_stress_mpa,energy_j,particle_i,particle_j,bond,borehole_pressure_mpa\n";
    auto it = std::back_inserter(out);
    for (std::size_t k = 0; k < cracks.size(); ++k) {
        const Crack& c = cracks[k];
        fmt::format_to(it, "{},{},{:.9g},", k, c.step, c.time);
        // Empty for a crack before injection (in the confinement).
        if (injection_time && c.time >= *injection_time)
            fmt::format_to(it, "{:.9g},", c.time - *injection_time);
        else if (injection_time)
            out.push_back(',');
        fmt::format_to(it,
                       "{:.9g},{:.9g},{:.6g},{:.9g},{},{},{:.6g},{:.6g},{:.6g},{},{},{},{:.6g}\n",
                       c.position.x / mm, c.position.y / mm, c.orientation * 180.0 / pi,
                       c.length / mm, crack_mode_name(c.mode), failure_criterion_name(c.criterion),
                       c.normal_stress / mpa, c.shear_stress / mpa, c.energy, c.particle_i,
                       c.particle_j, c.bond, c.borehole_pressure / mpa);
    }
    return out;
}

std::string stress_map_csv(const StressMap& map) {
    std::string out = "x_mm,y_mm,sigma_1_mpa,sigma_2_mpa,valid\n";
    auto it = std::back_inserter(out);
    for (std::int32_t iy = 0; iy < map.grid.ny; ++iy)
        for (std::int32_t ix = 0; ix < map.grid.nx; ++ix) {
            const Vec2 q = map.grid.point(ix, iy);
            const StressMapPoint& p = map.at(ix, iy);
            if (p.valid)
                fmt::format_to(it, "{:.9g},{:.9g},{:.9g},{:.9g},1\n", q.x / mm, q.y / mm,
                               p.principal.sigma_1 / mpa, p.principal.sigma_2 / mpa);
            else
                fmt::format_to(it, "{:.9g},{:.9g},,,0\n", q.x / mm, q.y / mm);
        }
    return out;
}

} // namespace hfdem
