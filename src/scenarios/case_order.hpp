#pragma once

// The order in which a distributed batch (`hfdem cases --mpi`, `--slurm-array`) starts
// its cases: the longest expected first, so that the last case to finish is a short one
// and no rank waits alone for a long case started at the end (docs/long-runs.md,
// "Batches on a cluster").

#include "scenarios/case_batch.hpp"

#include <vector>

namespace hfdem {

// What a case's run time grows with, as far as the case file tells before it runs.
struct CaseCostEstimate {
    // The specimen's area (less the borehole) over the mean disk area pi E[r^2] of radii
    // uniform in [r_min, r_max]: the particle count up to the packing's porosity, which
    // is alike for all cases. The cost of a step grows with it.
    double particles = 0.0;
    // The fluid's viscosity, Pa s: a more viscous fluid enters the rock more slowly, so
    // the injection lasts longer to the run's end (the reference run A1-high took 3 x the
    // wall time of A1-low, results/reference-R1000).
    double viscosity_pa_s = 0.0;
};

// The estimate of a case file; zeros for a file that does not load (its run fails at
// once, so it goes last).
CaseCostEstimate estimate_case_cost(const BatchCase& c);

// `cases` with the longest expected first: more particles first (model B's 0.5-1.0 mm
// disks before model A's 0.5-2.5 mm ones), then the more viscous fluid (-high before
// -low), then by name. The particle count leads rather than a product of the two because
// its effect on the cost of every step is certain, while the viscosity's effect on the
// injection's length varies with the rock (about 3 x for A1, the same as B's particle
// count over A's); a stable order of names breaks ties, so every rank and every
// array script agrees on it.
std::vector<BatchCase> longest_expected_first(std::vector<BatchCase> cases);

} // namespace hfdem
