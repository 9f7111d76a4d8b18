#pragma once

#include "io/case_config.hpp"
#include "scenarios/scenario_result.hpp"

namespace hfdem {

// The hydraulic fracturing test (spec sections 6 and 10, docs/hydrofrac.md): the bonded
// specimen with its borehole is confined by the servo walls with the fluid solver off,
// the fluid is switched on (rock domains at S_0, the borehole an open cavity, the sides
// as [fluid.boundary] says) and the borehole is pumped at the constant rate
// Q_in = R V_b / K_f (V_b its apparent volume at the start of injection) until a stop
// criterion of [injection] holds (by default a margin after the fluid reached the
// outline, the source's measurement point; docs/hydrofrac.md, "When a run ends").
// The timeseries has a row per output interval; summary.json gives the crack
// initiation pressure (the borehole pressure at the step of the first crack after
// injection starts), the breakdown pressure (the peak), the crack statistics, the
// saturated area at initiation, the crack aperture when the fluid first reaches the
// outline, the milestones (initiation, breakdown, fluid at the boundary, end), the Kirsch
// comparison before injection and the fluid balance. Snapshots at before_injection,
// before_initiation, breakdown and final (the middle two replayed exactly from the state kept at
// the start of each output interval) and every output.snapshot_interval_steps; stress maps at
// before_injection and before_initiation; progress on stderr. Checkpoints (the engine and
// HydrofracRecorder) every [checkpoint] interval, on a stop request and at the end; with
// RunOptions::resume the run continues from the checkpoint to the results of an uninterrupted run.
ScenarioResult run_hydrofrac(const CaseConfig& config, const RunOptions& options);

} // namespace hfdem
