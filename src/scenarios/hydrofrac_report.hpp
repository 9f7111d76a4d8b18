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

// `sample` added to `samples` (in step order) at its step, unless a sample of that step
// is there already: the row of the breakdown step, so that the pressure curve of
// timeseries.csv goes through the peak that summary.json reports.
void add_sample_in_step_order(std::vector<HydrofracSample>& samples, const HydrofracSample& sample);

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

// The fracture at a moment of the injection (a milestone of the report: initiation,
// breakdown, the fluid at the boundary, the end), the part measured on the state then;
// the crack counts, energies and length come from the catalogue's cracks of the steps
// before `step`. nullopt: not known (the aperture with no broken pair).
struct FractureMoment {
    std::int64_t step = 0; // engine steps done
    double time = 0.0;     // s, the run's clock
    double borehole_pressure = 0.0;
    std::optional<double> mean_crack_aperture; // m, spec section 10's mean max(0, d - d0)
    std::optional<double> saturated_area;      // m^2, the borehole's domain left out
};

// The moment of `simulation` as it is now.
FractureMoment fracture_moment_now(const Simulation& simulation, double thickness);

// The largest relative fall of the borehole pressure after its peak, 1 - P_min / P_peak
// over the samples after the peak and `final_pressure` (0 without a later sample): the
// breakdown is confirmed when it exceeds injection.breakdown_confirmation_drop.
double fall_after_peak(const std::vector<HydrofracSample>& samples, const PeakTracker& peak,
                       double final_pressure);

// The result of a run that got to the injection: the summary, the time series and the
// final state (the snapshots are the recorder's); `breakdown` is the moment of the
// pressure's peak (replayed by the caller: it is known only at the end).
ScenarioResult hydrofrac_result(const CaseConfig& config, const Simulation& simulation,
                                const HydrofracRecorder& recorder, const FractureMoment& breakdown,
                                const RunEnd& end);
// The partial result of a run stopped while confining (no fluid yet).
ScenarioResult confinement_partial_result(const CaseConfig& config, const Simulation& simulation,
                                          const HydrofracRecorder& recorder, const RunEnd& end);

} // namespace hfdem
