#pragma once

#include "core/index_set.hpp"
#include "fluid/domain_inventory.hpp"
#include "fluid/fluid_balance.hpp"
#include "fluid/fluid_graph.hpp"

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace hfdem {

// How the domain pressures advance over a step (spec section 8, numerical stability).
enum class FluidScheme : std::uint8_t {
    explicit_euler, // "explicit": flows from the pressures at the start of the step
    implicit_euler, // "implicit": backward Euler on the domain graph, stable for any dt
};
std::string_view fluid_scheme_name(FluidScheme scheme); // "explicit" / "implicit"
std::optional<FluidScheme> parse_fluid_scheme(std::string_view name);

// The linear solver of the implicit scheme.
enum class FluidLinearSolver : std::uint8_t {
    conjugate_gradient, // "cg": Jacobi-preconditioned CG, warm-started; Cholesky if it stalls
    cholesky,           // "cholesky": Eigen's SimplicialLDLT, numeric refactorisation per solve
};
std::string_view fluid_linear_solver_name(FluidLinearSolver solver);
std::optional<FluidLinearSolver> parse_fluid_linear_solver(std::string_view name);

struct PressureSolverOptions {
    FluidScheme scheme = FluidScheme::implicit_euler;
    FluidLinearSolver linear_solver = FluidLinearSolver::conjugate_gradient;
    double cg_tolerance = 1e-13;        // max |r_i / A_ii| / max |P| at which CG stops
    int cg_max_iterations = 400;        // past this the solve is redone by Cholesky
    int max_active_set_iterations = 50; // saturation-switch passes per step
};

// What one step did.
struct FluidStepReport {
    FluidScheme scheme = FluidScheme::implicit_euler;
    // The explicit bound at the start of the step: min over saturated domains of
    // V_r / (K_f sum C). Infinity when no saturated domain has an open channel.
    double explicit_stable_dt = std::numeric_limits<double>::infinity();
    int active_set_iterations = 0; // implicit: linear solves made
    bool active_set_converged = true;
    int cg_iterations = 0; // summed over the solves
    int cholesky_factorizations = 0;
    int domains_switched = 0;  // domains whose saturation state changed in the step
    int saturated_domains = 0; // after the step
};

// The explicit stability bound for a graph, its conductances and the current inventory
// (sufficient for a stable, monotone explicit step): min over saturated domains of
// V_r / (K_f sum C), the sum over the domain's channels to other domains and to
// fixed-pressure sides.
double explicit_stable_time_step(const DomainGraph& graph, const DomainInventory& inventory,
                                 std::span<const double> conductance,
                                 const FluidBoundaries& boundaries);

// Fills conductances on demand for PressureSolver::step's wet-region path: evaluate()
// must write C of each listed channel into the conductance span given to step() before
// it returns; evaluate_all() all of them.
class ChannelConductanceSource {
  public:
    virtual void evaluate(std::span<const std::int32_t> channels) = 0;
    virtual void evaluate_all() = 0;

  protected:
    ~ChannelConductanceSource() = default;
};

// Brings inventory entries up to date on demand for PressureSolver::step_wet_region,
// whose caller keeps the apparent volumes of the dry domains outside the wet region
// from an earlier step (docs/fluid-coupling.md): prepare(d) is called before the step
// reads anything of domain d but its saturation state (it joins T), prepare_all()
// before a full step; both may rewrite the entries of the inventory given to the step.
class DomainInventorySource {
  public:
    virtual void prepare(int domain) = 0;
    virtual void prepare_all() = 0;

  protected:
    ~DomainInventorySource() = default;
};

// The pressure update over one step on an abstract domain graph (E14, E17, E18 through
// the inventory of domain_inventory.hpp). Fluid moves only as channel volumes
// q_k = C_k (P_a - P_b) dt, each subtracted from one end and added to the other (or
// booked as boundary outflow), plus the injection: the balance closes to round-off.
//
// Use: set_topology() once per topology change (builds the sparse pattern and, for
// Cholesky, its symbolic analysis; allocates); then every step
// inventory.update_apparent_volumes(V_r) and step(). The step is allocation-free with
// the explicit scheme and the CG solver; the Cholesky path allocates inside Eigen's
// numeric factorisation (bounded scratch, no growth).
class PressureSolver {
  public:
    explicit PressureSolver(PressureSolverOptions options = {});
    ~PressureSolver();
    PressureSolver(PressureSolver&&) noexcept;
    PressureSolver& operator=(PressureSolver&&) noexcept;
    PressureSolver(const PressureSolver& other);
    PressureSolver& operator=(const PressureSolver& other);

    // Copies the graph. Throws std::invalid_argument on a node out of range or a channel
    // that joins two boundaries.
    void set_topology(const DomainGraph& graph);

    // Advances the inventory by dt: conductance[k] is C of channel k (E14), the
    // boundaries hold the side reservoirs, the injection adds Q_in dt to its domain.
    // Updates V_f and the pressures of `inventory` and books the volumes in `balance`.
    FluidStepReport step(DomainInventory& inventory, std::span<const double> conductance,
                         const FluidBoundaries& boundaries, const Injection& injection, double dt,
                         FluidBalance& balance);

    // The same step, bit for bit, at a cost proportional to the wet region rather than
    // to the whole graph (implicit scheme with CG; otherwise, or when CG stalls, it asks
    // `source` for every conductance and makes the full step). Fluid moves only through
    // channels with a pressurised end, so the step works on the live domains L (saturated
    // at the start, the injection domain, those next to a side reservoir at a non-zero
    // pressure, and any that saturates during the active-set passes), the live channels
    // (those incident to L; only their conductances are asked for) and the touched
    // domains T (L and the far ends of the live channels). It requires the pressures of
    // every domain outside T to be current (inventory.update_apparent_volumes() or
    // refresh_pressures() since the last change of V_f), and leaves channel_volumes()
    // zero outside the live channels. With `domains`, only the saturation state of
    // every domain need be current: each domain's entry is asked for (prepare) before
    // the step reads the rest of it, and prepare_all() comes before a full step.
    FluidStepReport step_wet_region(DomainInventory& inventory, std::span<const double> conductance,
                                    ChannelConductanceSource& source,
                                    const FluidBoundaries& boundaries, const Injection& injection,
                                    double dt, FluidBalance& balance,
                                    DomainInventorySource* domains = nullptr);
    // Whether the last step ran on the wet region (false: a full step, by scheme or
    // after a CG stall); then T (unsorted).
    bool last_step_was_wet_region() const { return last_wet_region_; }
    std::span<const int> touched_domains() const { return touched_; }
    // The channels of domain d (both ends a domain or one a reservoir; not self-loops),
    // increasing.
    std::span<const std::int32_t> domain_channels(int d) const {
        const auto b = static_cast<std::size_t>(domain_channel_start_[static_cast<std::size_t>(d)]);
        const auto e =
            static_cast<std::size_t>(domain_channel_start_[static_cast<std::size_t>(d) + 1]);
        return std::span<const std::int32_t>(domain_channel_).subspan(b, e - b);
    }

    // Volume moved through each channel in the last step, from node_a to node_b, m^3.
    std::span<const double> channel_volumes() const { return channel_volume_; }
    const PressureSolverOptions& options() const { return options_; }
    int domain_count() const { return domain_count_; }
    std::size_t channel_count() const { return node_a_.size(); }

  private:
    struct Linear; // Eigen matrix, its Cholesky factor, CG workspace

    void accumulate_channel_sums(const DomainInventory& inventory,
                                 std::span<const double> conductance,
                                 const FluidBoundaries& boundaries, FluidStepReport& report);
    // Channel volumes and the net volume per domain from the domain pressures p (clamped
    // at 0), with the per-side outflow of the step.
    void compute_flows(std::span<const double> p, std::span<const double> conductance,
                       const FluidBoundaries& boundaries, double dt);
    void solve_implicit(const DomainInventory& inventory, std::span<const double> conductance,
                        const FluidBoundaries& boundaries, const Injection& injection, double dt,
                        FluidStepReport& report);
    void solve_linear(FluidStepReport& report);
    void flow_through(std::size_t k, std::span<const double> p, std::span<const double> conductance,
                      const FluidBoundaries& boundaries, double dt);
    int switch_saturation(std::size_t d);
    void couple_entries(std::size_t k, std::span<const double> conductance, double dt,
                        double* value) const;
    void check_step(const DomainInventory& inventory, std::span<const double> conductance,
                    const Injection& injection, double dt) const;
    // The wet-region pieces (pressure_solver_local.cpp).
    void make_live(int d, ChannelConductanceSource& source, std::span<const double> conductance,
                   const DomainInventory& inventory, const FluidBoundaries& boundaries,
                   const Injection& injection, double dt);
    void touch(int d, const DomainInventory& inventory, const Injection& injection, double dt);
    bool solve_wet_region(const DomainInventory& inventory, std::span<const double> conductance,
                          ChannelConductanceSource& source, const FluidBoundaries& boundaries,
                          const Injection& injection, double dt, FluidStepReport& report);
    void finish_step(DomainInventory& inventory, bool all, std::span<const int> domains,
                     const Injection& injection, double dt, FluidBalance& balance,
                     FluidStepReport& report);

    PressureSolverOptions options_;
    int domain_count_ = 0;
    std::vector<int> node_a_, node_b_;
    std::vector<int> slot_ab_, slot_ba_;      // value index of (a, b) and (b, a); -1 if none
    std::vector<int> slot_diag_;              // value index of (d, d)
    std::vector<std::uint8_t> first_in_slot_; // the first channel writing its (a, b) entry
    std::vector<double> conductance_sum_, boundary_inflow_coeff_, channel_volume_, net_volume_;
    std::vector<std::uint8_t> active_;        // saturated in the current active set
    std::vector<std::uint8_t> was_saturated_; // at the start of the step
    std::array<double, 4> step_outflow_{};
    // Wet region: incidence (CSR by domain), membership flags and lists.
    std::vector<std::int32_t> domain_channel_start_, domain_channel_;
    std::vector<std::int32_t> reservoir_channels_;    // channels with a reservoir end, increasing
    IndexSet live_;                                   // L
    std::vector<std::uint8_t> in_touched_;            // per domain: in touched_
    std::vector<int> touched_;                        // T
    IndexSet live_channels_, previous_live_channels_; // of this and the last step
    std::vector<std::int32_t> new_channels_;          // made live by one make_live
    bool all_channels_dirty_ = false;
    bool last_wet_region_ = false; // a full step ran since the region was last cleared
    DomainInventorySource* inventory_source_ = nullptr; // during step_wet_region
    std::unique_ptr<Linear> linear_;
};

} // namespace hfdem
