#pragma once

// The ParaView files of a run's snapshots: each snapshot is written when it is taken
// (so a run that is stopped and resumed keeps those it had), and the series file
// snapshots.pvd is written from the list of what was written.

#include "io/vtk_writer.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace hfdem {

// One moment of a run for ParaView: the particles (velocity, spin, rotation, the fluid
// force, the E21 stress tensor and its principal stresses), the intact bonds as lines
// (spring forces), the cracks as line segments (mode, energy, time) and, when the fluid
// is on, the domains (outer boundary polygon of each, with pressure, saturation and
// volumes). scenarios/snapshot.hpp takes them from a simulation.
struct Snapshot {
    std::string label; // a file-name-safe name: "initial", "steady", "final"
    double time = 0.0; // s, the time the series shows it at
    std::int64_t step = 0;
    VtkPolyData particles;
    VtkPolyData bonds;   // empty without intact bonds
    VtkPolyData cracks;  // empty without cracks
    VtkPolyData domains; // empty without fluid
};

// The parts of a snapshot, in the order of the series' part numbers.
inline constexpr int snapshot_part_count = 4;
inline constexpr const char* snapshot_part_names[snapshot_part_count] = {"particles", "domains",
                                                                         "bonds", "cracks"};

// What a run keeps of a snapshot once its files are written: enough for the series.
struct SnapshotEntry {
    std::string label;
    double time = 0.0;
    std::int64_t step = 0;
    std::uint8_t parts = 0; // bit k: part k (snapshot_part_names) was written
};

// The entry of `snapshot`; its files DIR/snapshots/LABEL_PART.vtp (the particles always,
// the other parts when not empty) are written, each atomically, when `dir` is not empty.
SnapshotEntry write_snapshot_files(const std::filesystem::path& dir, const Snapshot& snapshot,
                                   VtkEncoding encoding);

// DIR/snapshots.pvd listing the snapshots in time order (a snapshot found later, like the
// breakdown, may come earlier); when two fall on the same time (a scheduled one at the
// breakdown step, say) the series lists the first only, so every (time, part) is listed
// once. Nothing when there are no entries.
void write_snapshot_series(const std::filesystem::path& dir,
                           const std::vector<SnapshotEntry>& entries);

} // namespace hfdem
