#pragma once

#include "fracture/crack.hpp"
#include "model/bonds.hpp"
#include "model/particles.hpp"

#include <nlohmann/json.hpp>
#include <string>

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
};

struct RunOptions {
    int threads = 1;
    bool quiet = false;
};

} // namespace hfdem
