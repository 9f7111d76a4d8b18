#pragma once

#include "fracture/crack.hpp"
#include "io/progress_line.hpp"
#include "io/snapshot_files.hpp"
#include "model/bonds.hpp"
#include "model/particles.hpp"

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace hfdem {

// What a scenario hands back to be written: the report and the final state. The
// scenario computes; the writers in io/ format.
struct ScenarioResult {
    nlohmann::ordered_json summary;
    std::string timeseries_csv;
    CrackCatalogue cracks;
    Particles particles;
    Bonds bonds;
    double thickness = 1.0;
    // The run's clock at the start of injection (hydrofrac): the origin of the
    // time_since_injection_s columns; none for a run without injection.
    std::optional<double> injection_time;
    // The ParaView snapshots of the run (written as they were taken, into
    // RunOptions::output_dir), listed in snapshots.pvd in time order.
    std::vector<SnapshotEntry> snapshots;
    // The signal that stopped the run before its end (SIGINT, SIGTERM), 0 when it ran
    // to its end; the report is then partial and summary["interrupted"] is true.
    int stop_signal = 0;
};

struct RunOptions {
    int threads = 1;
    bool quiet = false;
    // Where the run keeps its checkpoint (DIR/checkpoint.bin); empty: no checkpoints.
    std::filesystem::path checkpoint_file;
    // Continue from checkpoint_file instead of starting afresh.
    bool resume = false;
    // Asked every few hundred steps (RunSession::poll_stop_request): 0 to go on, or the
    // number of the signal that asks the run to stop (it then checkpoints and reports).
    // Unset: never stop early.
    std::function<int()> stop_signal;
    // Where the files made during the run go as they are made (snapshots, stress maps):
    // the run's output directory. Empty: they are not written.
    std::filesystem::path output_dir;
    // How the snapshots' .vtp files hold their numbers (`hfdem run --ascii-vtk`): a run
    // option, not a case key, since it changes no result (the case fingerprint ignores it).
    VtkEncoding vtk_encoding = VtkEncoding::binary;
    // Given each progress status, at most once a second of wall time, printed or not
    // (ProgressLine::observe; the Python API's progress callback). Unset: none.
    std::function<void(const ProgressStatus&)> progress;
};

// Writes summary.json, timeseries.csv, cracks.csv, particles.csv, bonds.csv and
// snapshots.pvd (the snapshots' own files are written during the run), each atomically.
void write_scenario_result(const std::filesystem::path& dir, const ScenarioResult& result);

} // namespace hfdem
