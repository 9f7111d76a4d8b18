#include "scenarios/snapshot.hpp"

#include "analysis/particle_stress.hpp"

#include <cmath>
#include <vector>

namespace hfdem {

namespace {

VtkPolyData domain_polydata(const FluidCoupling& fluid, std::span<const Vec2> position) {
    const FlowNetwork& network = fluid.network();
    const DomainInventory& inventory = fluid.inventory();
    std::vector<std::int32_t> begin{0};
    std::vector<std::int32_t> vertices;
    std::vector<double> pressure, saturation, apparent, fluid_volume;
    std::vector<std::int32_t> kind, id;
    for (std::int32_t d = 0; d < network.domain_count(); ++d) {
        // The outer boundary (counter-clockwise); holes are not drawn.
        const FlowCycle& outer = network.cycles(d)[0];
        const auto corners = network.cycle_corners(outer);
        if (corners.size() < 3)
            continue;
        for (const FlowCorner& c : corners)
            vertices.push_back(c.particle);
        begin.push_back(static_cast<std::int32_t>(vertices.size()));
        const auto k = static_cast<std::size_t>(d);
        pressure.push_back(inventory.pressure[k]);
        saturation.push_back(inventory.saturation(k));
        apparent.push_back(inventory.apparent_volume[k]);
        fluid_volume.push_back(inventory.fluid_volume[k]);
        kind.push_back(inventory.kind[k] == DomainKind::cavity ? 1 : 0);
        id.push_back(d);
    }
    if (vertices.empty())
        begin.clear();
    VtkPolyData data = polygons_polydata(position, begin, vertices);
    data.cell_data.push_back(vtk_scalars("pressure_pa", pressure));
    data.cell_data.push_back(vtk_scalars("saturation", saturation));
    data.cell_data.push_back(vtk_scalars("apparent_volume_m3", apparent));
    data.cell_data.push_back(vtk_scalars("fluid_volume_m3", fluid_volume));
    data.cell_data.push_back(vtk_integers("cavity", kind));
    data.cell_data.push_back(vtk_integers("domain", id));
    return data;
}

// The intact bonds as lines between the particle centres, with their spring forces
// (compression positive); `id` is the bond's row in bonds.csv, `i` and `j` its
// particles' (particles.csv's id).
VtkPolyData bond_polydata(const Simulation& simulation) {
    const Particles& p = simulation.particles();
    std::vector<Vec2> a, b;
    std::vector<double> normal, shear, moment;
    std::vector<std::int32_t> index, particle_i, particle_j;
    for (std::size_t k = 0; k < simulation.bonds().size(); ++k) {
        const Bond& bond = simulation.bonds()[k];
        if (!bond.intact)
            continue;
        a.push_back(p.position[static_cast<std::size_t>(bond.i)]);
        b.push_back(p.position[static_cast<std::size_t>(bond.j)]);
        normal.push_back(bond.normal_force);
        shear.push_back(bond.shear_force);
        moment.push_back(bond.moment);
        index.push_back(static_cast<std::int32_t>(k));
        particle_i.push_back(bond.i);
        particle_j.push_back(bond.j);
    }
    if (a.empty())
        return {};
    VtkPolyData data = segments_polydata(a, b);
    data.cell_data.push_back(vtk_scalars("normal_force_n", normal));
    data.cell_data.push_back(vtk_scalars("shear_force_n", shear));
    data.cell_data.push_back(vtk_scalars("moment_n_m", moment));
    data.cell_data.push_back(vtk_integers("id", index));
    data.cell_data.push_back(vtk_integers("i", particle_i));
    data.cell_data.push_back(vtk_integers("j", particle_j));
    return data;
}

// Each crack as a segment of length D through its position along its orientation (the
// crack line, perpendicular to the broken bond). `id` is its row in cracks.csv; `mode`
// and `criterion` are the codes of CrackMode and FailureCriterion (fracture/crack.hpp:
// mode 0 tensile, 1 shear; criterion 0 tension, 1 shear), whose names are cracks.csv's
// labels: ParaView colours by numbers, not by text.
VtkPolyData crack_polydata(const CrackCatalogue& cracks) {
    if (cracks.empty())
        return {};
    std::vector<Vec2> a, b;
    std::vector<double> energy, time, pressure;
    std::vector<std::int32_t> id, mode, criterion, step, bond;
    for (std::size_t k = 0; k < cracks.size(); ++k) {
        const Crack& c = cracks[k];
        const Vec2 half = 0.5 * c.length * Vec2{std::cos(c.orientation), std::sin(c.orientation)};
        a.push_back(c.position - half);
        b.push_back(c.position + half);
        id.push_back(static_cast<std::int32_t>(k));
        mode.push_back(static_cast<std::int32_t>(c.mode));
        criterion.push_back(static_cast<std::int32_t>(c.criterion));
        bond.push_back(c.bond);
        energy.push_back(c.energy);
        time.push_back(c.time);
        pressure.push_back(c.borehole_pressure);
        step.push_back(static_cast<std::int32_t>(c.step));
    }
    VtkPolyData data = segments_polydata(a, b);
    data.cell_data.push_back(vtk_integers("id", id));
    data.cell_data.push_back(vtk_integers("mode", mode));
    data.cell_data.push_back(vtk_integers("criterion", criterion));
    data.cell_data.push_back(vtk_scalars("energy_j", energy));
    data.cell_data.push_back(vtk_scalars("time_s", time));
    data.cell_data.push_back(vtk_integers("step", step));
    data.cell_data.push_back(vtk_scalars("borehole_pressure_pa", pressure));
    data.cell_data.push_back(vtk_integers("bond", bond));
    return data;
}

} // namespace

Snapshot take_snapshot(const Simulation& simulation, std::string label, double time) {
    Snapshot s;
    s.label = std::move(label);
    s.time = time;
    s.step = simulation.step_count();
    const Particles& p = simulation.particles();
    s.particles = particles_polydata(p.position, p.radius);
    // particles.csv's id: the particle's index.
    std::vector<std::int32_t> id(p.size());
    for (std::size_t k = 0; k < id.size(); ++k)
        id[k] = static_cast<std::int32_t>(k);
    s.particles.point_data.push_back(vtk_integers("id", id));
    s.particles.point_data.push_back(vtk_vectors("velocity_m_s", p.velocity));
    s.particles.point_data.push_back(vtk_scalars("spin_rad_s", p.spin));
    s.particles.point_data.push_back(vtk_scalars("rotation_rad", p.rotation));
    // E21, compression positive: the tensor (xx, yy, xy) and the principal stresses.
    const std::vector<StressTensor> stress = particle_stresses(simulation);
    std::vector<double> tensor, sigma_1, sigma_2, angle;
    tensor.reserve(3 * stress.size());
    for (const StressTensor& t : stress) {
        tensor.insert(tensor.end(), {t.sxx, t.syy, t.sxy});
        const Principal q = principal_stresses(t);
        sigma_1.push_back(q.sigma_1);
        sigma_2.push_back(q.sigma_2);
        angle.push_back(q.angle_rad);
    }
    s.particles.point_data.push_back(
        vtk_tuples("stress_xx_yy_xy_pa", std::move(tensor), {"xx", "yy", "xy"}));
    s.particles.point_data.push_back(vtk_scalars("sigma_1_pa", sigma_1));
    s.particles.point_data.push_back(vtk_scalars("sigma_2_pa", sigma_2));
    s.particles.point_data.push_back(vtk_scalars("sigma_1_angle_rad", angle));
    s.bonds = bond_polydata(simulation);
    s.cracks = crack_polydata(simulation.cracks());
    if (simulation.fluid().enabled()) {
        s.particles.point_data.push_back(
            vtk_vectors("fluid_force_n", simulation.fluid().fluid_force()));
        s.domains = domain_polydata(simulation.fluid(), p.position);
    }
    return s;
}

} // namespace hfdem
