#pragma once

#include "io/vtk_writer.hpp"
#include "simulation/simulation.hpp"

#include <string>

namespace hfdem {

// One moment of a run for ParaView: the particles (velocity, spin, rotation, the fluid
// force, the E21 stress tensor and its principal stresses), the intact bonds as lines
// (spring forces), the cracks as line segments (mode, energy, time) and, when the fluid
// is on, the domains (outer boundary polygon of each, with pressure, saturation and
// volumes). The io layer writes them as .vtp files and lists them in a .pvd series.
struct Snapshot {
    std::string label; // a file-name-safe name: "initial", "steady", "final"
    double time = 0.0; // s, the time the series shows it at
    std::int64_t step = 0;
    VtkPolyData particles;
    VtkPolyData bonds;   // empty without intact bonds
    VtkPolyData cracks;  // empty without cracks
    VtkPolyData domains; // empty without fluid
};

Snapshot take_snapshot(const Simulation& simulation, std::string label, double time);

} // namespace hfdem
