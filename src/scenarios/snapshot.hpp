#pragma once

#include "io/vtk_writer.hpp"
#include "simulation/simulation.hpp"

#include <string>

namespace hfdem {

// One moment of a run for ParaView: the particles (with velocity, spin and the fluid
// force) and, when the fluid is on, the domains (outer boundary polygon of each, with
// pressure, saturation and volumes). The io layer writes them as .vtp files and lists
// them in a .pvd series.
struct Snapshot {
    std::string label; // a file-name-safe name: "initial", "steady", "final"
    double time = 0.0; // s, the time the series shows it at
    VtkPolyData particles;
    VtkPolyData domains; // empty without fluid
};

Snapshot take_snapshot(const Simulation& simulation, std::string label, double time);

} // namespace hfdem
