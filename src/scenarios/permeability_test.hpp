#pragma once

#include "io/case_config.hpp"
#include "scenarios/scenario_result.hpp"

namespace hfdem {

// The permeability test (spec section 12, docs/calibration-tests.md): the bonded
// specimen, confined by servo walls if the case asks for it, is saturated at 0 Pa and
// flow is driven from the left side (fixed pressure P_in) to the right one (P_out)
// between sealed sides until it is steady; k = Q mu W / (H t (P_in - P_out)) (E26).
//
// The flow settles on the time scale of the specimen's hydraulic diffusion (about
// 0.1 s for k = 1e-17 m^2 over 0.2 m), 1e7 or more mechanical steps; the skeleton
// settles in about 1e4. So the test runs in three phases: (1) fluid-only implicit
// steps on the skeleton as consolidated, growing geometrically from the mechanical
// step, to steady state; (2) fully coupled steps until the skeleton has settled under
// the seepage forces; (3) fluid-only steps to steady state again. k is that of phase 3;
// summary.json also gives phase 1's.
ScenarioResult run_permeability(const CaseConfig& config, const RunOptions& options);

} // namespace hfdem
