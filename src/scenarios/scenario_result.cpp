#include "scenarios/scenario_result.hpp"

#include "io/atomic_file.hpp"
#include "io/table_writers.hpp"
#include "mechanics/bond_law.hpp"

#include <vector>

namespace hfdem {

void write_scenario_result(const std::filesystem::path& dir, const ScenarioResult& result) {
    std::vector<BondStress> stresses;
    stresses.reserve(result.bonds.size());
    for (const Bond& b : result.bonds)
        stresses.push_back(bond_stress(b, result.thickness));
    write_file_atomically(dir / "summary.json", result.summary.dump(2) + "\n");
    write_file_atomically(dir / "timeseries.csv", result.timeseries_csv);
    write_file_atomically(dir / "cracks.csv", cracks_csv(result.cracks, result.injection_time));
    write_file_atomically(dir / "particles.csv", particles_csv(result.particles));
    write_file_atomically(dir / "bonds.csv", bonds_csv(result.bonds, stresses));
    write_snapshot_series(dir, result.snapshots);
}

} // namespace hfdem
