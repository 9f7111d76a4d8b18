#include "io/output_directory.hpp"

#include "io/atomic_file.hpp"
#include "io/table_writers.hpp"

#include <stdexcept>

namespace hfdem {

void prepare_output_directory(const std::filesystem::path& dir, bool overwrite) {
    namespace fs = std::filesystem;
    if (fs::exists(dir)) {
        if (!fs::is_directory(dir))
            throw std::runtime_error("output path " + dir.string() +
                                     " exists and is not a directory");
        if (!overwrite && !fs::is_empty(dir))
            throw std::runtime_error("output directory " + dir.string() +
                                     " is not empty; choose another or pass --overwrite");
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
}

} // namespace hfdem
