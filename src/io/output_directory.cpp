#include "io/output_directory.hpp"

#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"
#include "io/plot_runner.hpp"
#include "io/table_writers.hpp"
#include "io/vtk_writer.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>
#include <vector>

namespace hfdem {

void prepare_output_directory(const std::filesystem::path& dir, OutputMode mode) {
    namespace fs = std::filesystem;
    const fs::path checkpoint = dir / checkpoint_file_name;
    if (mode == OutputMode::resume) {
        if (!fs::is_directory(dir))
            throw CheckpointError("cannot resume: the output directory " + dir.string() +
                                  " does not exist (run without --resume to start the run)");
        if (!fs::exists(checkpoint))
            throw CheckpointError("cannot resume: " + dir.string() + " holds no " +
                                  std::string(checkpoint_file_name) +
                                  " (nothing to resume; run without --resume to start afresh)");
        return;
    }
    if (fs::exists(dir)) {
        if (!fs::is_directory(dir))
            throw std::runtime_error("output path " + dir.string() +
                                     " exists and is not a directory");
        if (mode == OutputMode::fresh && !fs::is_empty(dir))
            throw std::runtime_error("output directory " + dir.string() +
                                     " is not empty; choose another, pass --overwrite to replace "
                                     "its results, or --resume to continue the run it holds");
        // A checkpoint left by an earlier run is not this run's: never resume from it.
        fs::remove(checkpoint);
        // Nor are its figures (a run with --no-plots would leave them looking current).
        fs::remove_all(dir / plot_directory_name);
        return;
    }
    fs::create_directories(dir);
}

void write_scenario_result(const std::filesystem::path& dir, const ScenarioResult& result) {
    write_file_atomically(dir / "summary.json", result.summary.dump(2) + "\n");
    write_file_atomically(dir / "timeseries.csv", result.timeseries_csv);
    write_file_atomically(dir / "cracks.csv", cracks_csv(result.cracks));
    write_file_atomically(dir / "particles.csv", particles_csv(result.particles));
    write_file_atomically(dir / "bonds.csv", bonds_csv(result.bonds, result.thickness));
    for (const auto& m : result.stress_maps)
        write_file_atomically(dir / m.file, stress_map_csv(m.map));
    if (result.snapshots.empty())
        return;
    // Each snapshot is up to four datasets of one time step of the series: part 0 the
    // particles, 1 the domains, 2 the intact bonds, 3 the cracks. The series lists them in
    // time order (a snapshot found later, like the breakdown, may come earlier); when two
    // snapshots fall on the same time (a scheduled one at the breakdown step, say) both
    // are written but the series lists the first only, so every (time, part) is listed once.
    std::vector<const Snapshot*> order;
    for (const Snapshot& s : result.snapshots)
        order.push_back(&s);
    std::stable_sort(order.begin(), order.end(),
                     [](const Snapshot* a, const Snapshot* b) { return a->time < b->time; });
    std::filesystem::create_directories(dir / "snapshots");
    PvdSeries series(dir / "snapshots.pvd");
    const auto listed = [&](double time, int part) {
        for (const auto& e : series.entries())
            if (e.time == time && e.part == part)
                return true;
        return false;
    };
    for (const Snapshot* s : order) {
        const std::pair<const char*, const VtkPolyData*> parts[] = {{"particles", &s->particles},
                                                                    {"domains", &s->domains},
                                                                    {"bonds", &s->bonds},
                                                                    {"cracks", &s->cracks}};
        for (int part = 0; part < 4; ++part) {
            const auto& [name, data] = parts[part];
            if (part > 0 && data->points.empty())
                continue;
            const std::string file = "snapshots/" + s->label + "_" + name + ".vtp";
            write_vtp(dir / file, *data);
            if (!listed(s->time, part))
                series.add(s->time, file, part);
        }
    }
    series.write();
}

} // namespace hfdem
