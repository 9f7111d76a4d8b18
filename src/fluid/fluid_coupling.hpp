#pragma once

// The fluid half of a coupled step (spec sections 8 and 9): which pairs adjoin, the
// flow network they form, the channel apertures from the pairs' spring forces, the
// pressure update of the domains and the fluid forces on the particles. The engine
// (simulation/) calls step() once per mechanical step between the force evaluation
// and the integration; docs/fluid-model.md describes every choice.

#include "core/index_set.hpp"
#include "core/vec2.hpp"
#include "fluid/apparent_volumes.hpp"
#include "fluid/channel_law.hpp"
#include "fluid/domain_inventory.hpp"
#include "fluid/domain_transfer.hpp"
#include "fluid/flow_network.hpp"
#include "fluid/fluid_balance.hpp"
#include "fluid/fluid_graph.hpp"
#include "fluid/pressure_solver.hpp"
#include "model/bonds.hpp"
#include "model/contacts.hpp"
#include "model/particles.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace hfdem {

// Everything the fluid stage is configured with, SI units.
struct FluidParameters {
    ChannelLawParameters channel; // w0, sigma_0 (E15, E16)
    FluidProperties fluid;        // mu, K_f (E14, E17)
    InventoryParameters inventory;
    // g_s: a pair stays adjoining while its gap d - r_i - r_j stays below this; once
    // past it, only contact makes it adjoin again (spec section 8). Must not exceed
    // the neighbour skin, so no adjoining contact leaves the candidate list.
    double separation_limit = 0.25e-3; // m
    FluidBoundaries boundaries{};      // per side: no_flow or fixed_pressure
    PressureSolverOptions solver;
    // Loops over fewer items run on one thread (as MechanicsParameters); results
    // never depend on it.
    std::int64_t parallel_min_items = 1024;
    // How the apparent volumes are kept (apparent_volumes.hpp): `lazy` (with the
    // implicit scheme and CG; the others update every domain every step) or
    // `every_step`, the reference. The results are the same bit for bit.
    VolumeUpdate volume_update = VolumeUpdate::lazy;
    // Multi-rate flow (docs/fluid-coupling.md, "Multi-rate flow"): the flow (apertures,
    // E14 and the backward-Euler pressure solve) runs every this many steps, over their
    // summed length, while the storage law (E17/E18) and the forces (E19/E20) follow
    // every step. 1: every step. Larger values need the implicit scheme.
    std::int64_t flow_interval_steps = 1;
};

// Where the pair of one channel is held: bonds()[index] or contacts()[index].
struct ChannelSource {
    std::int32_t index = 0;
    bool contact = false;
    bool operator==(const ChannelSource&) const = default;
};

// What the fluid stage keeps between steps beyond the records' adjoining flags: the
// checkpoint's share of the fluid (the network is rebuilt from `network_pairs` at
// `network_position`, which reproduces its numbering exactly).
struct FluidState {
    bool enabled = false;
    std::vector<ParticlePair> network_pairs;
    std::vector<Vec2> network_position;
    std::vector<std::int32_t> borehole_ring;
    double width = 0.0; // the specimen outline of the nearest-side rule
    double height = 0.0;
    DomainInventory inventory;
    FluidBalance balance;
    double injection_rate = 0.0; // m^3/s into the borehole domain
    double time = 0.0;           // fluid time, s (advances in fluid-only steps too)
    std::int64_t topology_changes = 0;
    std::int64_t steps = 0;
    // What the last step's E19/E20 forces were, on the particles it forced (in the order
    // it forced them): read by a snapshot taken before the next step.
    std::vector<std::int32_t> forced_particles;
    std::vector<Vec2> forced_force;
    std::vector<double> forced_moment;
    // The phase of the multi-rate flow: steps and their summed length since the last flow
    // step, and the side flow rates of that step (the mean over its interval).
    std::int64_t flow_pending_steps = 0;
    double flow_pending_time = 0.0;
    std::array<double, 4> side_inflow_rate{};
};

// Wall-clock seconds spent in each part of the stage, cumulative since start() (the
// per-stage breakdown of the benchmarks; a few clock reads per step).
struct FluidStageTimes {
    double adjacency = 0.0; // flags and the adjoining list
    double topology = 0.0;  // rebuilds, transfers and solver patterns on changes
    // Polygon areas and the inventory update of the step's eager set (the domains the
    // pressure update reaches beyond it are updated within `solve`).
    double volumes = 0.0;
    double apertures = 0.0; // E15, E16, E14
    double solve = 0.0;     // the pressure update and the side flows
    double forces = 0.0;    // E19, E20
    double total() const { return adjacency + topology + volumes + apertures + solve + forces; }
};

// Counters of what the stage did, cumulative since start().
struct FluidStageStatistics {
    FluidStageTimes times;
    std::int64_t steps = 0;
    // Steps that ran the flow (all of them when flow_interval_steps is 1), and those of
    // them that came before their interval was over (a topology change or a domain the
    // storage law saturated: the flow must know the new pressurised set).
    std::int64_t flow_steps = 0;
    std::int64_t early_flow_steps = 0;
    std::int64_t topology_changes = 0;
    double max_explicit_stable_dt_ratio = 0.0; // max over steps of dt / explicit bound
    FluidStepReport last_step;
    ApparentVolumeStatistics volumes; // domain updates, full passes (cumulative)
};

class FluidCoupling {
  public:
    // Switches the fluid on: marks every bonded or touching pair adjoining, builds the
    // network, fills every rock domain to S_0 (E18) and makes the borehole domain (the
    // face of `borehole_ring`, if any) an open cavity. `outline` is the specimen's
    // [0, width] x [0, height] (for the nearest-side rule of the outer boundary).
    void start(const FluidParameters& parameters, const Particles& particles, Bonds& bonds,
               Contacts& contacts, std::span<const std::int32_t> borehole_ring, double width,
               double height, double thickness);
    bool enabled() const { return enabled_; }

    // One coupled step of length dt at the current positions: adjacency (updating the
    // records' flags), topology change with the conservative transfer, V_r, apertures,
    // the pressure update and the fluid forces (fluid_force(), fluid_moment()).
    // Allocation-free while the topology does not change. `contact_list_revision` names
    // the contact list (a new value whenever the records were relisted; the default,
    // unknown, makes the step compare the adjoining pairs in full).
    static constexpr std::int64_t unknown_revision = -1;
    void step(const Particles& particles, Bonds& bonds, Contacts& contacts, double dt,
              std::int64_t contact_list_revision = unknown_revision);

    // The constant-rate source into the borehole domain (spec section 10).
    void set_injection_rate(double rate) { injection_rate_ = rate; }
    double injection_rate() const { return injection_rate_; }
    // Fixes the inventory for a saturated start: every domain full at 0 Pa (the
    // permeability test). Resets the balance.
    void saturate_all();
    void set_boundaries(const FluidBoundaries& boundaries) { parameters_.boundaries = boundaries; }

    // Results of the last step.
    std::span<const Vec2> fluid_force() const { return fluid_force_; }
    std::span<const double> fluid_moment() const { return fluid_moment_; }
    // Apertures and conductances: the implicit step evaluates only the channels of the
    // wet region (pressure_solver.hpp, step_wet_region); evaluate_all_apertures() makes
    // every entry current.
    std::span<const double> aperture() const { return aperture_; }
    std::span<const double> conductance() const { return conductance_; }
    void evaluate_all_apertures(const Particles& particles, const Bonds& bonds,
                                const Contacts& contacts);
    // The particles whose fluid force or moment may be non-zero after the last step (the
    // others have exactly zero), each once.
    std::span<const std::int32_t> forced_particles() const { return forced_particles_; }
    std::span<const ChannelSource> channel_sources() const { return sources_; }
    // Flow rate through each channel in the last flow step (the mean over its interval),
    // from its plus to its minus side.
    double channel_flow_rate(std::size_t channel) const;
    // Flow into the specimen through each side in the last flow step, the mean over its
    // interval (m^3/s, negative: out).
    const std::array<double, 4>& side_inflow_rate() const { return side_inflow_rate_; }
    // The network and the inventory after the last step, every domain's area and V_r at
    // that step's fluid stage: the domains the step left behind (dry, far from any
    // event, apparent_volumes.hpp) are brought up to date first, which changes no result.
    const FlowNetwork& network() const;
    const DomainInventory& inventory() const;
    // The same without bringing them up to date (for a reader every step): everything is
    // exact but the areas, apparent_volume and what derives from it (pore_volume,
    // saturation()) of the unsaturated domains the last step left behind, which may be
    // those of an earlier step. Exact for every domain: P, V_f, V_s, the floor, the
    // kinds and flags, saturated(), the event counters; V_r of every saturated domain.
    const FlowNetwork& network_unsynchronised() const { return network_; }
    const DomainInventory& inventory_unsynchronised() const { return inventory_; }
    const FluidBalance& balance() const { return balance_; }
    FluidBalanceReport balance_report() const;
    const FluidParameters& parameters() const { return parameters_; }
    const FluidStageStatistics& statistics() const { return statistics_; }
    std::int32_t borehole_domain() const { return network_.borehole_domain(); }
    double borehole_pressure() const;
    double time() const { return time_; }

    FluidState state() const;
    // Continues from a state() taken with the same records (bonds, contacts) in place.
    void restore(const FluidParameters& parameters, const FluidState& state,
                 const Particles& particles, const Bonds& bonds, const Contacts& contacts,
                 double thickness);
    // The bonds broken in this step (before step()): the adjacency pass visits only
    // broken bonds and contacts while the contact list stays the same.
    void note_broken_bonds(std::span<const std::int32_t> bonds);

  private:
    // Updates the records' adjoining flags and fills pairs_/sources_; true when the
    // adjoining set differs from the network's.
    // With `unchanged_list` (the contact records are those of the last call) and no
    // flag flipped, the pairs are the last ones: nothing is listed or compared.
    void list_broken_bonds(const Bonds& bonds);
    bool collect_adjoining(const Particles& particles, Bonds& bonds, Contacts& contacts,
                           bool unchanged_list = false);
    // pairs_ and sources_ from the records' adjoining flags, bonds first, in record order.
    void list_adjoining_pairs(const Bonds& bonds, const Contacts& contacts);
    void rebuild_network(std::span<const Vec2> position, std::span<const double> radius);
    void change_topology(const Particles& particles);
    void set_solver_topology(std::span<const double> radius);
    VolumeUpdate volume_update_mode() const;
    void synchronise() const; // the domains the last step left behind, up to date
    class ApertureSource;     // the ChannelConductanceSource of a step
    class VolumeSource;       // the DomainInventorySource of a step
    // E15/E16 and E14 for one channel into aperture_ / conductance_.
    void evaluate_channel(std::size_t k, const Particles& particles, const Bonds& bonds,
                          const Contacts& contacts);
    // E19/E20 from the current pressures. After a flow step over the channels its region
    // (or the full step) says may push; between flow steps over those of the domains that
    // may be pressurised (flow_domains_), with their apertures (E15/E16) at this step.
    void compute_forces(const Particles& particles, const Bonds& bonds, const Contacts& contacts,
                        bool after_flow);
    // flow_domains_: every saturated domain (after a full step, a restore, a switch-on).
    void list_saturated_domains();
    double side_pressure(std::int32_t side) const;
    bool sealed_side(std::int32_t side) const; // a specimen side with no_flow

    FluidParameters parameters_;
    bool enabled_ = false;
    double width_ = 0.0;
    double height_ = 0.0;
    double thickness_ = 1.0;
    double injection_rate_ = 0.0;
    double time_ = 0.0;
    std::vector<std::int32_t> borehole_ring_;

    // Mutable: brought up to date by the const readers (synchronise), which changes no
    // result (the entries become what the every-step update writes).
    mutable FlowNetwork network_;
    FlowNetwork next_network_; // the other buffer of a topology change
    DomainTransfer transfer_;
    mutable DomainInventory inventory_;
    mutable ApparentVolumes volumes_;
    FluidBalance balance_;
    PressureSolver solver_;
    FluidStageStatistics statistics_;

    std::vector<ParticlePair> network_pairs_; // the pairs the network was built from
    std::vector<Vec2> network_position_;      // the positions it was built at
    std::vector<ParticlePair> pairs_;         // this step's adjoining pairs
    std::vector<ChannelSource> sources_;
    // Per channel: E19's (P+ - P-) t (domain pressures, the outside at 0), E20's
    // (w/2)(P+ - P-) t and s: the forces are -(r arc + drag) s on both particles.
    struct ChannelPush {
        double arc = 0.0;
        double drag = 0.0;
        Vec2 s{};
    };
    std::vector<ChannelPush> channel_push_;
    std::vector<int> node_a_, node_b_;
    std::vector<double> closure_force_;           // F0 of each channel (E15)
    std::vector<double> conductance_factor_;      // t / (12 mu L_p): C = w^3 x this (E14)
    std::vector<std::int32_t> boundary_channels_; // channels with a side reservoir
    std::vector<double> aperture_, conductance_;
    std::vector<double> domain_volume_scratch_;
    std::vector<Vec2> fluid_force_;
    std::vector<double> fluid_moment_;
    std::array<double, 4> side_inflow_rate_{};
    double last_dt_ = 0.0;
    std::int64_t contact_list_revision_ = unknown_revision; // of the last collect
    std::vector<std::int32_t> broken_bonds_;                // every bond record that is not intact
    bool wet_region_step_ = false; // the last pressure step was step_wet_region's
    IndexSet force_channels_;      // after a wet-region step: the channels that may push
    std::vector<std::int32_t> forced_particles_;
    std::vector<std::uint8_t> particle_forced_; // per particle: in forced_particles_
    // Multi-rate flow: steps and their summed length since the last flow step, and the
    // domains that may be pressurised until the next one (a superset of the saturated
    // domains: the last flow step's region, or all saturated ones).
    std::int64_t flow_pending_steps_ = 0;
    double flow_pending_time_ = 0.0;
    std::vector<int> flow_domains_;
};

} // namespace hfdem
