#include "io/snapshot_files.hpp"

#include <algorithm>

namespace hfdem {

namespace {
std::string part_file(const std::string& label, int part) {
    return "snapshots/" + label + "_" + snapshot_part_names[part] + ".vtp";
}
} // namespace

SnapshotEntry write_snapshot_files(const std::filesystem::path& dir, const Snapshot& snapshot,
                                   VtkEncoding encoding) {
    SnapshotEntry entry{snapshot.label, snapshot.time, snapshot.step, 0};
    const VtkPolyData* parts[snapshot_part_count] = {&snapshot.particles, &snapshot.domains,
                                                     &snapshot.bonds, &snapshot.cracks};
    for (int part = 0; part < snapshot_part_count; ++part) {
        if (part > 0 && parts[part]->points.empty())
            continue;
        entry.parts |= static_cast<std::uint8_t>(1u << part);
        if (dir.empty())
            continue;
        std::filesystem::create_directories(dir / "snapshots");
        write_vtp(dir / part_file(snapshot.label, part), *parts[part], encoding);
    }
    return entry;
}

void write_snapshot_series(const std::filesystem::path& dir,
                           const std::vector<SnapshotEntry>& entries) {
    if (entries.empty())
        return;
    std::vector<const SnapshotEntry*> order;
    for (const SnapshotEntry& e : entries)
        order.push_back(&e);
    std::stable_sort(
        order.begin(), order.end(),
        [](const SnapshotEntry* a, const SnapshotEntry* b) { return a->time < b->time; });
    PvdSeries series(dir / "snapshots.pvd");
    const auto listed = [&](double time, int part) {
        for (const auto& e : series.entries())
            if (e.time == time && e.part == part)
                return true;
        return false;
    };
    for (const SnapshotEntry* s : order)
        for (int part = 0; part < snapshot_part_count; ++part)
            if ((s->parts & (1u << part)) != 0 && !listed(s->time, part))
                series.add(s->time, part_file(s->label, part), part);
    series.write();
}

} // namespace hfdem
