// PressureSolver::step_wet_region: the implicit step of pressure_solver.cpp restricted to
// the wet region. Fluid moves only through channels with a pressurised end (E14 with
// P = 0 in every unsaturated domain, E18), so a step needs only the live domains L, their
// channels, and the far ends of those channels (the touched domains T). Every loop below
// visits its items in the order the full step does (domains increasing, channels
// increasing, each domain's channels increasing), so the results are bit-identical.

#include "fluid/pressure_solver.hpp"
#include "fluid/pressure_solver_linear.hpp"

#include <algorithm>
#include <stdexcept>

namespace hfdem {

namespace {

std::size_t at(int i) {
    return static_cast<std::size_t>(i);
}

} // namespace

// d joins T: its known part of the balance and its starting point.
void PressureSolver::touch(int d, const DomainInventory& inventory, const Injection& injection,
                           double dt) {
    if (inventory_source_ != nullptr)
        inventory_source_->prepare(d); // before anything of d is read
    const std::size_t i = at(d);
    in_touched_[i] = 1;
    touched_.push_back(d);
    Linear& lin = *linear_;
    const double injected = d == injection.domain ? injection.rate * dt : 0.0;
    lin.excess[i] = inventory.fluid_volume[i] - inventory.pore_volume(i) + injected;
    active_[i] = inventory.saturated(i) ? 1 : 0; // was_saturated_, which the scan may not
                                                 // have reached yet
    lin.x[i] = active_[i] != 0 ? inventory.pressure[i] : 0.0; // warm start
    net_volume_[i] = 0.0;
}

// d joins L: its channels become live (conductances asked for), their far ends join T,
// and its row of the system is formed (E14 sums as accumulate_channel_sums makes them).
void PressureSolver::make_live(int d, ChannelConductanceSource& source,
                               std::span<const double> conductance,
                               const DomainInventory& inventory, const FluidBoundaries& boundaries,
                               const Injection& injection, double dt) {
    const std::size_t i = at(d);
    live_.insert(i);
    if (in_touched_[i] == 0)
        touch(d, inventory, injection, dt);
    new_channels_.clear();
    for (const std::int32_t k : domain_channels(d))
        if (live_channels_.insert(static_cast<std::size_t>(k)))
            new_channels_.push_back(k);
    source.evaluate(new_channels_);
    for (const std::int32_t k : new_channels_) {
        const auto c = static_cast<std::size_t>(k);
        channel_volume_[c] = 0.0;
        const int other = node_a_[c] == d ? node_b_[c] : node_a_[c];
        if (!is_reservoir_node(other) && in_touched_[at(other)] == 0)
            touch(other, inventory, injection, dt);
    }
    double sum = 0.0, inflow = 0.0;
    for (const std::int32_t k : domain_channels(d)) {
        const auto c = static_cast<std::size_t>(k);
        const int a = node_a_[c];
        const int b = node_b_[c];
        if (!is_reservoir_node(a) && !is_reservoir_node(b)) {
            sum += conductance[c];
        } else {
            const int side = is_reservoir_node(a) ? a : b;
            if (open_boundary(boundaries, side)) {
                sum += conductance[c];
                inflow += conductance[c] * boundary_pressure(boundaries, side);
            }
        }
    }
    conductance_sum_[i] = sum;
    boundary_inflow_coeff_[i] = inflow;
    Linear& lin = *linear_;
    const double inverse_modulus = 1.0 / inventory.bulk_modulus; // as solve_implicit has it
    lin.sat_diag[i] = inventory.apparent_volume[i] * inverse_modulus + dt * sum;
    lin.sat_rhs[i] = lin.excess[i] + dt * inflow;
}

FluidStepReport
PressureSolver::step_wet_region(DomainInventory& inventory, std::span<const double> conductance,
                                ChannelConductanceSource& source, const FluidBoundaries& boundaries,
                                const Injection& injection, double dt, FluidBalance& balance,
                                DomainInventorySource* domains) {
    // Asked for by touch() while the region grows; cleared on every way out.
    struct SourceScope {
        DomainInventorySource*& slot;
        ~SourceScope() { slot = nullptr; }
    } scope{inventory_source_};
    const auto full_step = [&] {
        inventory_source_ = nullptr;
        if (domains != nullptr)
            domains->prepare_all();
        source.evaluate_all();
        for (const int d : touched_)
            in_touched_[at(d)] = 0;
        touched_.clear();
        live_.clear();
        live_channels_.clear();
        all_channels_dirty_ = true; // the full step writes every channel volume
        last_wet_region_ = false;
        return step(inventory, conductance, boundaries, injection, dt, balance);
    };
    if (options_.scheme != FluidScheme::implicit_euler ||
        options_.linear_solver != FluidLinearSolver::conjugate_gradient)
        return full_step();
    check_step(inventory, conductance, injection, dt);
    inventory_source_ = domains;

    // The region of the last step goes; this step's is grown from its seeds.
    for (const int d : touched_)
        in_touched_[at(d)] = 0;
    touched_.clear();
    live_.clear();
    previous_live_channels_.swap(live_channels_);
    live_channels_.clear();

    FluidStepReport report;
    report.scheme = options_.scheme;
    const auto n = static_cast<std::size_t>(domain_count_);
    int saturated = 0;
    for (std::size_t d = 0; d < n; ++d) {
        was_saturated_[d] = inventory.saturated(d) ? 1 : 0;
        if (was_saturated_[d] != 0) {
            ++saturated;
            make_live(static_cast<int>(d), source, conductance, inventory, boundaries, injection,
                      dt);
        }
    }
    const auto seed = [&](int d) {
        if (!live_.contains(at(d)))
            make_live(d, source, conductance, inventory, boundaries, injection, dt);
    };
    if (injection.domain >= 0)
        seed(injection.domain);
    for (const std::int32_t k : reservoir_channels_) {
        const int a = node_a_[static_cast<std::size_t>(k)];
        const int b = node_b_[static_cast<std::size_t>(k)];
        const int side = is_reservoir_node(a) ? a : b;
        if (open_boundary(boundaries, side) && boundary_pressure(boundaries, side) != 0.0)
            seed(is_reservoir_node(a) ? b : a);
    }

    // The explicit bound over the saturated domains (all of them are live).
    double bound = std::numeric_limits<double>::infinity();
    live_.for_each([&](std::size_t d) {
        if (was_saturated_[d] != 0 && conductance_sum_[d] > 0.0)
            bound = std::min(bound, inventory.apparent_volume[d] /
                                        (inventory.bulk_modulus * conductance_sum_[d]));
    });
    report.explicit_stable_dt = bound;

    if (!solve_wet_region(inventory, conductance, source, boundaries, injection, dt, report))
        return full_step(); // CG stalled: the full step, with its Cholesky fallback

    if (all_channels_dirty_) {
        for (std::size_t k = 0; k < channel_volume_.size(); ++k)
            if (!live_channels_.contains(k))
                channel_volume_[k] = 0.0;
        all_channels_dirty_ = false;
    } else {
        previous_live_channels_.for_each([&](std::size_t k) {
            if (!live_channels_.contains(k))
                channel_volume_[k] = 0.0;
        });
    }
    last_wet_region_ = true;
    report.saturated_domains = saturated;
    finish_step(inventory, false, touched_, injection, dt, balance, report);
    return report;
}

// The active-set passes of solve_implicit over the region; false when CG stalls.
bool PressureSolver::solve_wet_region(const DomainInventory& inventory,
                                      std::span<const double> conductance,
                                      ChannelConductanceSource& source,
                                      const FluidBoundaries& boundaries, const Injection& injection,
                                      double dt, FluidStepReport& report) {
    Linear& lin = *linear_;
    double* value = lin.matrix.valuePtr();
    report.active_set_converged = false;
    for (int pass = 0; pass < options_.max_active_set_iterations; ++pass) {
        lin.active_rows.clear();
        live_.for_each([&](std::size_t i) { // increasing, as CG's sums need
            if (active_[i] != 0) {
                lin.active_rows.push_back(static_cast<int>(i));
                value[slot_diag_[i]] = lin.sat_diag[i];
                lin.rhs[i] = lin.sat_rhs[i];
            }
        });
        for (const int d : touched_)
            if (active_[at(d)] == 0) {
                lin.x[at(d)] = 0.0;
                lin.rhs[at(d)] = 0.0;
            }
        live_channels_.for_each([&](std::size_t k) { // increasing: first_in_slot_ holds
            couple_entries(k, conductance, dt, value);
        });
        if (!lin.active_rows.empty()) {
            const CscView view{domain_count_, lin.matrix.outerIndexPtr(),
                               lin.matrix.innerIndexPtr(), lin.matrix.valuePtr(),
                               slot_diag_.data()};
            const JacobiCgResult r =
                solve_jacobi_cg(view, lin.rhs, lin.x, lin.cg, options_.cg_tolerance,
                                options_.cg_max_iterations, lin.active_rows, touched_);
            report.cg_iterations += r.iterations;
            if (!r.converged)
                return false;
        }
        ++report.active_set_iterations;

        // compute_flows over the live channels (the others carry exactly nothing).
        for (const int d : touched_)
            net_volume_[at(d)] = 0.0;
        step_outflow_ = {};
        live_channels_.for_each([&](std::size_t k) { // increasing: the full step's sums
            flow_through(k, lin.x, conductance, boundaries, dt);
        });

        // The saturation switch over T (no domain outside it gains or has fluid to spare).
        int changed = 0;
        const std::size_t count = touched_.size(); // those touched later have no flows yet
        for (std::size_t t = 0; t < count; ++t) {
            const int d = touched_[t];
            const int switched = switch_saturation(at(d));
            changed += switched != 0 ? 1 : 0;
            if (switched > 0 && !live_.contains(at(d)))
                make_live(d, source, conductance, inventory, boundaries, injection, dt);
        }
        if (changed == 0) {
            report.active_set_converged = true;
            break;
        }
    }
    return true;
}

} // namespace hfdem
