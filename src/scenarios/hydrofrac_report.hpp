#pragma once

// The report of a hydraulic-fracturing run (docs/hydrofrac.md): summary.json built in
// SI from the recorder and the final state, the time series formatted from the
// samples, and the fracture's statistics.

#include "io/case_config.hpp"
#include "scenarios/hydrofrac_recorder.hpp"
#include "scenarios/scenario_result.hpp"
#include "simulation/simulation.hpp"

#include <optional>
#include <string>

namespace hfdem {

// timeseries.csv: one row per sample; time_s on the run's clock (that of cracks.csv and
// snapshots.pvd) and time_since_injection_s from `injection_time`.
std::string hydrofrac_timeseries_csv(const std::vector<HydrofracSample>& samples,
                                     double injection_time);

// The principal axis of the covariance of the crack positions, degrees from +x in
// [0, 180); nullopt for fewer than two cracks.
std::optional<double> fracture_azimuth(const CrackCatalogue& cracks);

// How the run ended, for the report.
struct RunEnd {
    std::string stop_reason;
    int stop_signal = 0;
    double wall_seconds = 0.0; // all sessions
    int threads = 1;
};

// The result of a run that got to the injection: the summary, the time series and the
// final state (the snapshots are the recorder's).
ScenarioResult hydrofrac_result(const CaseConfig& config, const Simulation& simulation,
                                const HydrofracRecorder& recorder, const RunEnd& end);
// The partial result of a run stopped while confining (no fluid yet).
ScenarioResult confinement_partial_result(const CaseConfig& config, const Simulation& simulation,
                                          const HydrofracRecorder& recorder, const RunEnd& end);

} // namespace hfdem
