#pragma once

#include "analysis/stress_map.hpp"
#include "fracture/crack.hpp"
#include "model/bonds.hpp"
#include "model/particles.hpp"
#include "scenarios/snapshot.hpp"

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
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
    // ParaView snapshots, each written as snapshots/LABEL_{particles,bonds,cracks,
    // domains}.vtp (empty parts left out) and listed in snapshots.pvd in time order.
    std::vector<Snapshot> snapshots;
    // Stress maps (E22), each written as `file` (stress_map_csv) in the run directory.
    struct NamedStressMap {
        std::string file;
        StressMap map;
    };
    std::vector<NamedStressMap> stress_maps;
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
    // Asked between bursts of steps (about every 0.1 s): 0 to go on, or the number of
    // the signal that asks the run to stop (it then checkpoints and reports). Unset:
    // never stop early.
    std::function<int()> stop_signal;
};

} // namespace hfdem
