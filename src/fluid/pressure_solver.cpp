#include "fluid/pressure_solver.hpp"

#include "core/error.hpp"
#include "fluid/jacobi_cg.hpp"
#include "fluid/pressure_solver_linear.hpp"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <stdexcept>
#include <string>

namespace hfdem {

namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();

void check_sizes(std::size_t channels, std::size_t conductances, int domains,
                 std::size_t inventory) {
    if (conductances != channels) {
        throw std::invalid_argument("pressure solver: one conductance per channel expected");
    }
    if (inventory != static_cast<std::size_t>(domains)) {
        throw std::invalid_argument("pressure solver: inventory and graph sizes differ");
    }
}

} // namespace

std::string_view fluid_scheme_name(FluidScheme scheme) {
    return scheme == FluidScheme::explicit_euler ? "explicit" : "implicit";
}

std::optional<FluidScheme> parse_fluid_scheme(std::string_view name) {
    if (name == "explicit") {
        return FluidScheme::explicit_euler;
    }
    if (name == "implicit") {
        return FluidScheme::implicit_euler;
    }
    return std::nullopt;
}

std::string_view fluid_linear_solver_name(FluidLinearSolver solver) {
    return solver == FluidLinearSolver::cholesky ? "cholesky" : "cg";
}

std::optional<FluidLinearSolver> parse_fluid_linear_solver(std::string_view name) {
    if (name == "cg") {
        return FluidLinearSolver::conjugate_gradient;
    }
    if (name == "cholesky") {
        return FluidLinearSolver::cholesky;
    }
    return std::nullopt;
}

double explicit_stable_time_step(const DomainGraph& graph, const DomainInventory& inventory,
                                 std::span<const double> conductance,
                                 const FluidBoundaries& boundaries) {
    check_sizes(graph.node_a.size(), conductance.size(), graph.domain_count, inventory.size());
    std::vector<double> sum(inventory.size(), 0.0);
    for (std::size_t k = 0; k < graph.node_a.size(); ++k) {
        const int a = graph.node_a[k];
        const int b = graph.node_b[k];
        if (a == b) {
            continue;
        }
        if (!is_reservoir_node(a) && !is_reservoir_node(b)) {
            sum[static_cast<std::size_t>(a)] += conductance[k];
            sum[static_cast<std::size_t>(b)] += conductance[k];
        } else {
            const int domain = is_reservoir_node(a) ? b : a;
            const int side = is_reservoir_node(a) ? a : b;
            if (open_boundary(boundaries, side)) {
                sum[static_cast<std::size_t>(domain)] += conductance[k];
            }
        }
    }
    double bound = infinity;
    for (std::size_t d = 0; d < inventory.size(); ++d) {
        if (inventory.saturated(d) && sum[d] > 0.0) {
            bound =
                std::min(bound, inventory.apparent_volume[d] / (inventory.bulk_modulus * sum[d]));
        }
    }
    return bound;
}

PressureSolver::PressureSolver(PressureSolverOptions options)
    : options_(options), linear_(std::make_unique<Linear>()) {}
PressureSolver::~PressureSolver() = default;
PressureSolver::PressureSolver(PressureSolver&&) noexcept = default;
PressureSolver& PressureSolver::operator=(PressureSolver&&) noexcept = default;

// A copy has the same options and topology; its factorisation and CG workspace are
// made afresh (they hold no state that outlives a step: CG starts from the pressures).
PressureSolver::PressureSolver(const PressureSolver& other)
    : options_(other.options_), linear_(std::make_unique<Linear>()) {
    if (!other.node_a_.empty() || other.domain_count_ > 0)
        set_topology({other.domain_count_, other.node_a_, other.node_b_});
}
PressureSolver& PressureSolver::operator=(const PressureSolver& other) {
    if (this != &other)
        *this = PressureSolver(other);
    return *this;
}

void PressureSolver::set_topology(const DomainGraph& graph) {
    if (graph.node_a.size() != graph.node_b.size() || graph.domain_count < 0) {
        throw std::invalid_argument("set_topology: node arrays of different sizes");
    }
    const int n = graph.domain_count;
    const std::size_t channels = graph.node_a.size();
    for (std::size_t k = 0; k < channels; ++k) {
        const int a = graph.node_a[k];
        const int b = graph.node_b[k];
        const auto valid = [n](int node) {
            return node < n && node >= reservoir_node(WallSide::top);
        };
        if (!valid(a) || !valid(b) || (is_reservoir_node(a) && is_reservoir_node(b))) {
            throw std::invalid_argument("set_topology: channel " + std::to_string(k) +
                                        " has a bad end node");
        }
    }
    domain_count_ = n;
    node_a_.assign(graph.node_a.begin(), graph.node_a.end());
    node_b_.assign(graph.node_b.begin(), graph.node_b.end());

    std::vector<Eigen::Triplet<double>> entries;
    entries.reserve(static_cast<std::size_t>(n) + 2 * channels);
    for (int d = 0; d < n; ++d) {
        entries.emplace_back(d, d, 1.0);
    }
    for (std::size_t k = 0; k < channels; ++k) {
        const int a = node_a_[k];
        const int b = node_b_[k];
        if (a != b && !is_reservoir_node(a) && !is_reservoir_node(b)) {
            entries.emplace_back(a, b, 0.0);
            entries.emplace_back(b, a, 0.0);
        }
    }
    Linear& lin = *linear_;
    lin.matrix.resize(n, n);
    lin.matrix.setFromTriplets(entries.begin(), entries.end());
    lin.matrix.makeCompressed();
    const int* start = lin.matrix.outerIndexPtr();
    const int* row = lin.matrix.innerIndexPtr();
    const auto slot = [&](int r, int c) {
        const int* first = row + start[c];
        const int* last = row + start[c + 1];
        const int* it = std::lower_bound(first, last, r);
        return static_cast<int>(it - row);
    };
    slot_diag_.resize(static_cast<std::size_t>(n));
    for (int d = 0; d < n; ++d) {
        slot_diag_[static_cast<std::size_t>(d)] = slot(d, d);
    }
    slot_ab_.assign(channels, -1);
    slot_ba_.assign(channels, -1);
    first_in_slot_.assign(channels, 0);
    std::vector<std::uint8_t> slot_taken(static_cast<std::size_t>(lin.matrix.nonZeros()), 0);
    for (std::size_t k = 0; k < channels; ++k) {
        const int a = node_a_[k];
        const int b = node_b_[k];
        if (a != b && !is_reservoir_node(a) && !is_reservoir_node(b)) {
            slot_ab_[k] = slot(a, b);
            slot_ba_[k] = slot(b, a);
            // Both entries of the pair: a parallel channel may list it as (b, a).
            auto& taken = slot_taken[static_cast<std::size_t>(slot_ab_[k])];
            first_in_slot_[k] = taken == 0 ? 1 : 0;
            taken = 1;
            slot_taken[static_cast<std::size_t>(slot_ba_[k])] = 1;
        }
    }
    const auto m = static_cast<std::size_t>(n);
    conductance_sum_.assign(m, 0.0);
    boundary_inflow_coeff_.assign(m, 0.0);
    net_volume_.assign(m, 0.0);
    active_.assign(m, 0);
    was_saturated_.assign(m, 0);
    channel_volume_.assign(channels, 0.0);
    lin.rhs.assign(m, 0.0);
    lin.active_rows.reserve(m);
    lin.x.assign(m, 0.0);
    lin.excess.assign(m, 0.0);
    lin.sat_diag.assign(m, 0.0);
    lin.sat_rhs.assign(m, 0.0);
    lin.eigen_rhs.resize(n);
    lin.eigen_x.resize(n);
    lin.cg.resize(n);
    lin.analysed = false; // symbolic analysis on the first Cholesky solve of this pattern

    // The wet region's incidence: each domain's channels in increasing order (the order
    // in which the full step's loops meet them, so that sums come out bit-identical).
    domain_channel_start_.assign(m + 1, 0);
    reservoir_channels_.clear();
    for (std::size_t k = 0; k < channels; ++k) {
        const int a = node_a_[k];
        const int b = node_b_[k];
        if (a == b)
            continue;
        if (is_reservoir_node(a) || is_reservoir_node(b))
            reservoir_channels_.push_back(static_cast<std::int32_t>(k));
        for (const int node : {a, b})
            if (!is_reservoir_node(node))
                ++domain_channel_start_[static_cast<std::size_t>(node) + 1];
    }
    for (std::size_t d = 0; d < m; ++d)
        domain_channel_start_[d + 1] += domain_channel_start_[d];
    domain_channel_.assign(static_cast<std::size_t>(domain_channel_start_[m]), 0);
    std::vector<std::int32_t> fill(domain_channel_start_.begin(), domain_channel_start_.end() - 1);
    for (std::size_t k = 0; k < channels; ++k) {
        const int a = node_a_[k];
        const int b = node_b_[k];
        if (a == b)
            continue;
        for (const int node : {a, b})
            if (!is_reservoir_node(node))
                domain_channel_[static_cast<std::size_t>(fill[static_cast<std::size_t>(node)]++)] =
                    static_cast<std::int32_t>(k);
    }
    live_.resize(m);
    in_touched_.assign(m, 0);
    touched_.clear();
    touched_.reserve(m);
    live_channels_.resize(channels);
    previous_live_channels_.resize(channels);
    new_channels_.reserve(channels);
    all_channels_dirty_ = false;
}

void PressureSolver::accumulate_channel_sums(const DomainInventory& inventory,
                                             std::span<const double> conductance,
                                             const FluidBoundaries& boundaries,
                                             FluidStepReport& report) {
    std::fill(conductance_sum_.begin(), conductance_sum_.end(), 0.0);
    std::fill(boundary_inflow_coeff_.begin(), boundary_inflow_coeff_.end(), 0.0);
    for (std::size_t k = 0; k < node_a_.size(); ++k) {
        const int a = node_a_[k];
        const int b = node_b_[k];
        if (a == b) {
            continue;
        }
        const double c = conductance[k];
        if (!is_reservoir_node(a) && !is_reservoir_node(b)) {
            conductance_sum_[static_cast<std::size_t>(a)] += c;
            conductance_sum_[static_cast<std::size_t>(b)] += c;
        } else {
            const int domain = is_reservoir_node(a) ? b : a;
            const int side = is_reservoir_node(a) ? a : b;
            if (open_boundary(boundaries, side)) {
                conductance_sum_[static_cast<std::size_t>(domain)] += c;
                boundary_inflow_coeff_[static_cast<std::size_t>(domain)] +=
                    c * boundary_pressure(boundaries, side);
            }
        }
    }
    double bound = infinity;
    for (std::size_t d = 0; d < inventory.size(); ++d) {
        if (inventory.saturated(d) && conductance_sum_[d] > 0.0) {
            bound = std::min(bound, inventory.apparent_volume[d] /
                                        (inventory.bulk_modulus * conductance_sum_[d]));
        }
    }
    report.explicit_stable_dt = bound;
}

void PressureSolver::compute_flows(std::span<const double> p, std::span<const double> conductance,
                                   const FluidBoundaries& boundaries, double dt) {
    std::fill(net_volume_.begin(), net_volume_.end(), 0.0);
    step_outflow_ = {};
    for (std::size_t k = 0; k < node_a_.size(); ++k)
        flow_through(k, p, conductance, boundaries, dt);
}

// E14 for channel k: one number per channel, taken from one end and given to the other
// (or booked as the outflow of a side); nothing through a sealed side or a self-loop.
void PressureSolver::flow_through(std::size_t k, std::span<const double> p,
                                  std::span<const double> conductance,
                                  const FluidBoundaries& boundaries, double dt) {
    const int a = node_a_[k];
    const int b = node_b_[k];
    if (a == b || (is_reservoir_node(a) && !open_boundary(boundaries, a)) ||
        (is_reservoir_node(b) && !open_boundary(boundaries, b))) {
        channel_volume_[k] = 0.0;
        return;
    }
    const auto node_pressure = [&](int node) {
        return is_reservoir_node(node) ? boundary_pressure(boundaries, node)
                                       : std::max(0.0, p[static_cast<std::size_t>(node)]);
    };
    const double q = dt * conductance[k] * (node_pressure(a) - node_pressure(b));
    channel_volume_[k] = q;
    if (is_reservoir_node(a))
        step_outflow_[static_cast<int>(reservoir_side(a))] -= q;
    else
        net_volume_[static_cast<std::size_t>(a)] -= q;
    if (is_reservoir_node(b))
        step_outflow_[static_cast<int>(reservoir_side(b))] += q;
    else
        net_volume_[static_cast<std::size_t>(b)] += q;
}

// Channel k's off-diagonal entries (a, b) and (b, a): -dt C when both ends are in the
// active set, else 0. Channels in increasing order: the first of parallel channels
// writes the shared entry, the others add.
void PressureSolver::couple_entries(std::size_t k, std::span<const double> conductance, double dt,
                                    double* value) const {
    if (slot_ab_[k] < 0)
        return;
    const bool coupled = active_[static_cast<std::size_t>(node_a_[k])] != 0 &&
                         active_[static_cast<std::size_t>(node_b_[k])] != 0;
    const double v = coupled ? -dt * conductance[k] : 0.0;
    if (first_in_slot_[k] != 0) {
        value[slot_ab_[k]] = v;
        value[slot_ba_[k]] = v;
    } else {
        value[slot_ab_[k]] += v;
        value[slot_ba_[k]] += v;
    }
}

// The active-set switch of domain d after a solve (solve_implicit): it leaves the set at
// P < 0 and joins it when the step's inflow would overfill it. +1 joined, -1 left.
int PressureSolver::switch_saturation(std::size_t d) {
    if (active_[d] != 0) {
        if (linear_->x[d] < 0.0) {
            active_[d] = 0;
            return -1;
        }
    } else if (linear_->excess[d] + net_volume_[d] > 0.0) {
        active_[d] = 1;
        return 1;
    }
    return 0;
}

void PressureSolver::solve_linear(FluidStepReport& report) {
    Linear& lin = *linear_;
    if (options_.linear_solver == FluidLinearSolver::conjugate_gradient) {
        const CscView view{domain_count_, lin.matrix.outerIndexPtr(), lin.matrix.innerIndexPtr(),
                           lin.matrix.valuePtr(), slot_diag_.data()};
        // Only the saturated rows: the others are identity rows at 0 Pa (bit-identical
        // to the full solve, at a cost proportional to the saturated domains).
        const JacobiCgResult r =
            solve_jacobi_cg(view, lin.rhs, lin.x, lin.cg, options_.cg_tolerance,
                            options_.cg_max_iterations, lin.active_rows);
        report.cg_iterations += r.iterations;
        if (r.converged) {
            return;
        }
    }
    if (!lin.analysed) {
        lin.cholesky.analyzePattern(lin.matrix);
        lin.analysed = true;
    }
    lin.cholesky.factorize(lin.matrix);
    ++report.cholesky_factorizations;
    if (lin.cholesky.info() != Eigen::Success) {
        throw SimulationError("implicit pressure solve: Cholesky factorisation failed");
    }
    const auto n = static_cast<std::size_t>(domain_count_);
    for (std::size_t d = 0; d < n; ++d) {
        lin.eigen_rhs[static_cast<Eigen::Index>(d)] = lin.rhs[d];
    }
    lin.eigen_x = lin.cholesky.solve(lin.eigen_rhs);
    for (std::size_t d = 0; d < n; ++d) {
        lin.x[d] = lin.eigen_x[static_cast<Eigen::Index>(d)];
    }
}

// Backward Euler with the saturation switch as an active set (a semismooth Newton
// iteration on V_f^{n+1} = V_f^n + dt sum Q(P^{n+1}) + Q_in dt, P = max(0, (V_f - V_p)/c)):
//   saturated d:   (c_d + dt sum C) P_d - dt sum_(saturated j) C_dj P_j
//                      = V_f - V_p + Q_in dt + dt sum_(fixed sides) C P_side
//   unsaturated d: P_d = 0 (it only takes what its saturated neighbours push in).
// After each solve a saturated domain with P < 0 leaves the set and an unsaturated one
// whose V_f would exceed V_p joins it; repeat until nothing changes.
void PressureSolver::solve_implicit(const DomainInventory& inventory,
                                    std::span<const double> conductance,
                                    const FluidBoundaries& boundaries, const Injection& injection,
                                    double dt, FluidStepReport& report) {
    Linear& lin = *linear_;
    const auto n = static_cast<std::size_t>(domain_count_);
    const double inverse_modulus = 1.0 / inventory.bulk_modulus;
    for (std::size_t d = 0; d < n; ++d) {
        const double injected = static_cast<int>(d) == injection.domain ? injection.rate * dt : 0.0;
        lin.excess[d] = inventory.fluid_volume[d] - inventory.pore_volume(d) + injected;
        // c_d = V_r / K_f: the storage of a saturated domain (E17).
        lin.sat_diag[d] = inventory.apparent_volume[d] * inverse_modulus + dt * conductance_sum_[d];
        lin.sat_rhs[d] = lin.excess[d] + dt * boundary_inflow_coeff_[d];
        active_[d] = was_saturated_[d];
        lin.x[d] = active_[d] != 0 ? inventory.pressure[d] : 0.0; // warm start
    }
    double* value = lin.matrix.valuePtr();
    report.active_set_converged = false;
    for (int pass = 0; pass < options_.max_active_set_iterations; ++pass) {
        lin.active_rows.clear();
        for (std::size_t d = 0; d < n; ++d) {
            const bool sat = active_[d] != 0;
            if (sat)
                lin.active_rows.push_back(static_cast<int>(d));
            value[slot_diag_[d]] = sat ? lin.sat_diag[d] : 1.0;
            lin.rhs[d] = sat ? lin.sat_rhs[d] : 0.0;
            if (!sat) {
                lin.x[d] = 0.0;
            }
        }
        // Every off-diagonal entry belongs to one or more channels (parallel channels
        // share it): the first one writes it, the others add, so nothing is zeroed first.
        for (std::size_t k = 0; k < node_a_.size(); ++k)
            couple_entries(k, conductance, dt, value);
        solve_linear(report);
        ++report.active_set_iterations;
        for (std::size_t d = 0; d < n; ++d) {
            if (active_[d] == 0) {
                lin.x[d] = 0.0;
            }
        }
        compute_flows(lin.x, conductance, boundaries, dt);
        int changed = 0;
        for (std::size_t d = 0; d < n; ++d)
            changed += switch_saturation(d) != 0 ? 1 : 0;
        if (changed == 0) {
            report.active_set_converged = true;
            break;
        }
    }
}

FluidStepReport PressureSolver::step(DomainInventory& inventory,
                                     std::span<const double> conductance,
                                     const FluidBoundaries& boundaries, const Injection& injection,
                                     double dt, FluidBalance& balance) {
    check_step(inventory, conductance, injection, dt);
    FluidStepReport report;
    report.scheme = options_.scheme;
    accumulate_channel_sums(inventory, conductance, boundaries, report);
    const auto n = static_cast<std::size_t>(domain_count_);
    for (std::size_t d = 0; d < n; ++d) {
        was_saturated_[d] = inventory.saturated(d) ? 1 : 0;
    }
    if (options_.scheme == FluidScheme::explicit_euler) {
        compute_flows(inventory.pressure, conductance, boundaries, dt);
    } else {
        solve_implicit(inventory, conductance, boundaries, injection, dt, report);
    }
    finish_step(inventory, true, {}, injection, dt, balance, report);
    return report;
}

void PressureSolver::check_step(const DomainInventory& inventory,
                                std::span<const double> conductance, const Injection& injection,
                                double dt) const {
    check_sizes(node_a_.size(), conductance.size(), domain_count_, inventory.size());
    if (!(dt > 0.0)) {
        throw std::invalid_argument("pressure solver: dt must be positive");
    }
    if (injection.domain >= domain_count_ || injection.domain < -1) {
        throw std::invalid_argument("pressure solver: injection domain out of range");
    }
}

// The inventory update: the same channel volumes for both ends (exact balance). Over
// all domains or over `domains` (the wet region's touched domains).
void PressureSolver::finish_step(DomainInventory& inventory, bool all, std::span<const int> domains,
                                 const Injection& injection, double dt, FluidBalance& balance,
                                 FluidStepReport& report) {
    const std::size_t count = all ? inventory.size() : domains.size();
    const auto domain = [&](std::size_t k) {
        return all ? k : static_cast<std::size_t>(domains[k]);
    };
    for (std::size_t k = 0; k < count; ++k)
        inventory.fluid_volume[domain(k)] += net_volume_[domain(k)];
    if (injection.domain >= 0) {
        const double injected = injection.rate * dt;
        inventory.fluid_volume[static_cast<std::size_t>(injection.domain)] += injected;
        balance.add_injected(injected);
    }
    for (int s = 0; s < 4; ++s) {
        if (step_outflow_[s] != 0.0) {
            balance.add_outflow(static_cast<WallSide>(s), step_outflow_[s]);
        }
    }
    // report.saturated_domains holds the count at the start when not `all`.
    if (all)
        report.saturated_domains = 0;
    for (std::size_t k = 0; k < count; ++k) {
        const std::size_t d = domain(k);
        inventory.pressure[d] =
            inventory_pressure(inventory.fluid_volume[d], inventory.pore_volume(d),
                               inventory.apparent_volume[d], inventory.bulk_modulus);
        const std::uint8_t sat = inventory.saturated(d) ? 1 : 0;
        report.saturated_domains += sat - (all ? 0 : was_saturated_[d]);
        report.domains_switched += sat != was_saturated_[d] ? 1 : 0;
    }
}

} // namespace hfdem
