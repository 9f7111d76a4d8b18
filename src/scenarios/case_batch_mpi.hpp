#pragma once

// `mpirun -n K hfdem cases --mpi ...`: the batch of case_batch.hpp over the ranks of an
// MPI job (docs/long-runs.md, "Batches on a cluster"). Rank 0 hands the cases out one
// at a time, longest expected first (case_order.hpp), to whichever rank asks next, and
// runs cases itself between its answers; each rank runs its case as the serial batch
// does (run_case_batch of that one case: the child `hfdem run`, OUT/<case>/run.log and
// batch.json, the skip of a finished case, the resume of a checkpoint), so results,
// logs and resumes are the serial batch's. The caller writes the table on rank 0.
//
// The MPI code lives in case_batch_mpi.cpp, built into the program only (not into the
// library or the Python module) when CMake finds MPI (HFDEM_MPI); without it,
// case_batch_without_mpi.cpp says how to get it.

#include "scenarios/case_batch.hpp"

#include <vector>

namespace hfdem {

// False when the program was built without MPI.
bool mpi_batch_available();

struct MpiBatchOutcome {
    bool is_rank_zero = false; // the rank that writes the table and reports the outcome
    BatchOutcome outcome;      // on rank 0: the sums over all ranks
};

// Runs `cases` (in this order of hand-out) over the ranks: every rank calls it with
// the same arguments. `options.threads` 0: each rank's share of its node's CPUs (the
// node's hardware threads over its ranks, at most the CPUs the rank is bound to).
// `options.jobs` is not used: a rank runs one case at a time. Initializes and finalizes
// MPI. Throws BatchError when the program was built without MPI.
MpiBatchOutcome run_case_batch_mpi(const std::vector<BatchCase>& cases, BatchOptions options);

} // namespace hfdem
