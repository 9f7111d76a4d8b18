#pragma once

#include "io/case_config.hpp"
#include "scenarios/platen_recorder.hpp"
#include "scenarios/scenario_result.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace hfdem {

// A specimen squeezed between a fixed bottom platen and a top platen moving down at
// strain_rate x height, with no side walls; it stops once the stress has fallen below
// stop_fraction_of_peak x peak after the peak, or at max_strain.
struct PlatenTestRun {
    std::vector<PlatenSample> samples;
    std::size_t peak_index = 0;
    std::string stop_reason;
    std::size_t gauge_region_particles = 0; // the central gauge's particles
    ScenarioResult result; // summary holds the common keys; the caller adds its own
};

// The walls of a platen test: the bottom and top platens only (left, right, bottom, top).
inline constexpr std::array<bool, 4> platen_test_walls = {false, false, true, true};

PlatenTestRun run_platen_test(const CaseConfig& config, const RunOptions& options);

// Secant slope between the first pre-peak crossings of low x peak and high x peak:
// returns {d stress / d axial strain, d lateral strain / d axial strain}, with the
// platen closure and the edge particles' width (valid), and with the central gauge
// region's strains (gauge_valid).
struct ElasticFit {
    double young_modulus = 0.0;
    double poisson_ratio = 0.0;
    bool valid = false;
    double gauge_young_modulus = 0.0;
    double gauge_poisson_ratio = 0.0;
    bool gauge_valid = false;
};
ElasticFit fit_elastic(const std::vector<PlatenSample>& samples, std::size_t peak_index,
                       double low_fraction, double high_fraction);

ScenarioResult run_ucs(const CaseConfig& config, const RunOptions& options);
ScenarioResult run_brazilian(const CaseConfig& config, const RunOptions& options);

} // namespace hfdem
