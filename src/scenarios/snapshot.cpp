#include "scenarios/snapshot.hpp"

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

} // namespace

Snapshot take_snapshot(const Simulation& simulation, std::string label, double time) {
    Snapshot s;
    s.label = std::move(label);
    s.time = time;
    const Particles& p = simulation.particles();
    s.particles = particles_polydata(p.position, p.radius);
    s.particles.point_data.push_back(vtk_vectors("velocity_m_s", p.velocity));
    s.particles.point_data.push_back(vtk_scalars("spin_rad_s", p.spin));
    s.particles.point_data.push_back(vtk_scalars("rotation_rad", p.rotation));
    if (simulation.fluid().enabled()) {
        s.particles.point_data.push_back(
            vtk_vectors("fluid_force_n", simulation.fluid().fluid_force()));
        s.domains = domain_polydata(simulation.fluid(), p.position);
    }
    return s;
}

} // namespace hfdem
