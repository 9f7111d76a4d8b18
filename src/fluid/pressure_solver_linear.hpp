#pragma once

// The implicit system of PressureSolver, shared by its full (pressure_solver.cpp) and
// wet-region (pressure_solver_local.cpp) steps. Internal to the solver.

#include "fluid/jacobi_cg.hpp"
#include "fluid/pressure_solver.hpp"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <vector>

namespace hfdem {

// The implicit system, all domains as unknowns with one fixed pattern (the channel
// graph): a saturated domain's row is its backward-Euler balance; an unsaturated one is
// decoupled (identity row, P = 0, and the coupling entries of its neighbours set to 0).
// So the pattern, and the symbolic Cholesky analysis, change only with the topology.
struct PressureSolver::Linear {
    Eigen::SparseMatrix<double> matrix;
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> cholesky;
    bool analysed = false;
    std::vector<double> rhs;
    std::vector<double> x;
    std::vector<double> excess;   // V_f - V_p + Q_in dt (the known part of the balance)
    std::vector<double> sat_diag; // c_d + dt sum C, c_d = V_r / K_f
    std::vector<double> sat_rhs;  // excess + dt sum_(fixed sides) C P_side
    Eigen::VectorXd eigen_rhs, eigen_x;
    JacobiCgWorkspace cg;
    std::vector<int> active_rows; // the saturated domains of the current pass, increasing
};

} // namespace hfdem
