#pragma once

#include <span>
#include <vector>

namespace hfdem {

// A square sparse matrix in compressed-column form, both triangles stored (as Eigen's
// SparseMatrix<double> holds it): column j has the rows row[start[j]..start[j+1]), its
// diagonal entry at value[diagonal[j]].
struct CscView {
    int size = 0;
    const int* start = nullptr;
    const int* row = nullptr;
    const double* value = nullptr;
    const int* diagonal = nullptr; // value index of (j, j) for every column j
};

// Scratch vectors of the solver; sized once, reused every solve (no allocation).
struct JacobiCgWorkspace {
    std::vector<double> residual, preconditioned, direction, product, inverse_diagonal;
    void resize(int n);
};

struct JacobiCgResult {
    int iterations = 0;
    bool converged = false;
    double relative_correction = 0.0; // max |r_i / A_ii| / max |x_i| at the end
};

// Conjugate gradients with the Jacobi (diagonal) preconditioner for a symmetric
// positive definite A, starting from the guess in x. Stops when every row's Jacobi
// correction is small, max_i |(b - A x)_i / A_ii| <= tolerance max_i |x_i|, or after
// max_iterations. Allocation-free.
//
// With `active_rows` (increasing row indices) only those rows are solved: the other
// rows must be decoupled from them (zero entries between the two sets) and keep their
// x. The result on the active rows is bit-identical to the full solve of a system whose
// other rows are identity rows with a zero right-hand side and x = 0 (they add exact
// zeros to every sum), at a cost proportional to the active rows. The direction entries
// of the other rows are zeroed first: all of them, or only `clear_rows` when given
// (which must then hold every row outside `active_rows` that the pattern couples to one
// of them; x must be 0 there): the cost stays proportional to the rows near the active
// ones.
JacobiCgResult solve_jacobi_cg(const CscView& a, std::span<const double> b, std::span<double> x,
                               JacobiCgWorkspace& work, double tolerance, int max_iterations,
                               std::span<const int> active_rows = {},
                               std::span<const int> clear_rows = {});

} // namespace hfdem
