#include "io/output_directory.hpp"

#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"
#include "io/plot_runner.hpp"
#include "io/table_writers.hpp"
#include "io/vtk_writer.hpp"

#include <stdexcept>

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
    if (result.snapshots.empty())
        return;
    // Each snapshot is two datasets (parts 0 and 1) of one time step of the series.
    std::filesystem::create_directories(dir / "snapshots");
    PvdSeries series(dir / "snapshots.pvd");
    for (const Snapshot& s : result.snapshots) {
        const std::string particles = "snapshots/" + s.label + "_particles.vtp";
        write_vtp(dir / particles, s.particles);
        series.add(s.time, particles, 0);
        if (s.domains.points.empty())
            continue;
        const std::string domains = "snapshots/" + s.label + "_domains.vtp";
        write_vtp(dir / domains, s.domains);
        series.add(s.time, domains, 1);
    }
    series.write();
}

} // namespace hfdem
