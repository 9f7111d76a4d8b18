#include "fluid/jacobi_cg.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

namespace hfdem {

namespace {

// The rows a solve works on: all of them, or the listed ones (increasing order).
struct Rows {
    std::span<const int> list;
    std::size_t count = 0;
    bool all = true;
    std::size_t operator[](std::size_t k) const {
        return all ? k : static_cast<std::size_t>(list[k]);
    }
};

// y = A x on the solve's rows (column j of the symmetric CSC matrix is row j).
void multiply(const CscView& a, const Rows& rows, const double* x, double* y) {
    for (std::size_t k = 0; k < rows.count; ++k) {
        const std::size_t j = rows[k];
        double sum = 0.0;
        for (int p = a.start[j]; p < a.start[j + 1]; ++p) {
            sum += a.value[p] * x[a.row[p]];
        }
        y[j] = sum;
    }
}

double dot(const Rows& rows, const std::vector<double>& u, const std::vector<double>& v) {
    double s = 0.0;
    for (std::size_t k = 0; k < rows.count; ++k) {
        const std::size_t i = rows[k];
        s += u[i] * v[i];
    }
    return s;
}

} // namespace

void JacobiCgWorkspace::resize(int n) {
    const auto m = static_cast<std::size_t>(n);
    residual.assign(m, 0.0);
    preconditioned.assign(m, 0.0);
    direction.assign(m, 0.0);
    product.assign(m, 0.0);
    inverse_diagonal.assign(m, 0.0);
}

JacobiCgResult solve_jacobi_cg(const CscView& a, std::span<const double> b, std::span<double> x,
                               JacobiCgWorkspace& work, double tolerance, int max_iterations,
                               std::span<const int> active_rows, std::span<const int> clear_rows) {
    const auto n = static_cast<std::size_t>(a.size);
    const Rows rows{active_rows, active_rows.empty() ? n : active_rows.size(), active_rows.empty()};
    auto& r = work.residual;
    auto& z = work.preconditioned;
    auto& p = work.direction;
    auto& q = work.product;
    auto& inv = work.inverse_diagonal;

    JacobiCgResult result;
    bool zero_rhs = true;
    for (std::size_t k = 0; k < rows.count; ++k) {
        zero_rhs = zero_rhs && b[rows[k]] == 0.0;
    }
    if (zero_rhs) {
        for (std::size_t k = 0; k < rows.count; ++k)
            x[rows[k]] = 0.0;
        result.converged = true;
        return result;
    }
    if (!rows.all) {
        // Columns outside the rows couple to them with zero entries; their direction
        // entries are zeroed so that no stale value can enter a product.
        if (clear_rows.empty())
            std::fill(p.begin(), p.end(), 0.0);
        for (const int row : clear_rows)
            p[static_cast<std::size_t>(row)] = 0.0;
    }
    for (std::size_t k = 0; k < rows.count; ++k) {
        const std::size_t j = rows[k];
        inv[j] = 1.0 / a.value[a.diagonal[j]];
    }
    // The stopping test in the unknown's units: the Jacobi correction r_i / A_ii of every
    // row against the largest |x_i|. A 2-norm of r would let rows with a small diagonal
    // (small, weakly coupled domains) keep large errors next to rows with a large one.
    const auto ratio_of = [](double z_max, double x_max) {
        return x_max > 0.0 ? z_max / x_max : std::numeric_limits<double>::infinity();
    };
    multiply(a, rows, x.data(), q.data());
    double rz = 0.0, z_max = 0.0, x_max = 0.0;
    for (std::size_t k = 0; k < rows.count; ++k) {
        const std::size_t i = rows[k];
        r[i] = b[i] - q[i];
        z[i] = inv[i] * r[i];
        p[i] = z[i];
        rz += r[i] * z[i];
        z_max = std::max(z_max, std::abs(z[i]));
        x_max = std::max(x_max, std::abs(x[i]));
    }
    double ratio = ratio_of(z_max, x_max);
    while (ratio > tolerance && result.iterations < max_iterations) {
        multiply(a, rows, p.data(), q.data());
        const double pq = dot(rows, p, q);
        if (!(pq > 0.0)) {
            break; // breakdown: not SPD, or nothing left to reduce
        }
        const double alpha = rz / pq;
        double rz_next = 0.0;
        z_max = 0.0;
        x_max = 0.0;
        for (std::size_t k = 0; k < rows.count; ++k) {
            const std::size_t i = rows[k];
            x[i] += alpha * p[i];
            r[i] -= alpha * q[i];
            z[i] = inv[i] * r[i];
            rz_next += r[i] * z[i];
            z_max = std::max(z_max, std::abs(z[i]));
            x_max = std::max(x_max, std::abs(x[i]));
        }
        const double beta = rz_next / rz;
        rz = rz_next;
        for (std::size_t k = 0; k < rows.count; ++k) {
            const std::size_t i = rows[k];
            p[i] = z[i] + beta * p[i];
        }
        ratio = ratio_of(z_max, x_max);
        ++result.iterations;
    }
    result.converged = ratio <= tolerance;
    result.relative_correction = ratio;
    return result;
}

} // namespace hfdem
