#pragma once

#include "fluid/fluid_coupling.hpp"
#include "fracture/crack.hpp"
#include "mechanics/dashpot_sweep.hpp"
#include "mechanics/incidence.hpp"
#include "mechanics/neighbour_grid.hpp"
#include "mechanics/pair_force.hpp"
#include "mechanics/pair_loop.hpp"
#include "mechanics/scatter_blocks.hpp"
#include "mechanics/servo.hpp"
#include "mechanics/stable_time_step.hpp"
#include "model/bonds.hpp"
#include "model/contacts.hpp"
#include "model/material.hpp"
#include "model/particles.hpp"
#include "model/walls.hpp"
#include "simulation/simulation_state.hpp"

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace hfdem {

struct MechanicsParameters {
    RockMaterial rock;
    WallMaterial wall;
    DampingParameters damping;
    double neighbour_skin = 0.25e-3; // m: pairs closer than r_i + r_j + skin are candidates
    ServoParameters servo;
    // Loops over fewer items than this run on one thread: below it a parallel region
    // costs more than it saves (and oversubscribed runs spin). Results never depend on it.
    std::int64_t parallel_min_items = 1024;
    TimeStepEstimate step_estimate = TimeStepEstimate::automatic; // [time] step_estimate
};

// The stages of one step, in their order (Simulation::step), for the optional timers.
enum class StepStage {
    neighbours,  // Verlet-skin check and, when due, the neighbour and contact rebuild
    bonds,       // bond forces and the strength test (E5-E10)
    contacts,    // unbonded contact forces (section 4)
    wall_forces, // wall contacts
    gather,      // per-particle sums of the pair forces
    fluid,       // the fluid stage (apertures, pressure solve, E19/E20 forces)
    breakage,    // the crack catalogue of this step's broken bonds
    integration, // leapfrog update and the drift check
    wall_motion, // servo walls
};
inline constexpr std::size_t step_stage_count = 9;
inline constexpr const char* step_stage_names[step_stage_count] = {
    "neighbours", "bonds",    "contacts",    "wall-forces", "gather",
    "fluid",      "breakage", "integration", "wall-motion"};

// Wall-clock seconds spent in each stage since timing was switched on.
struct StepStageTimes {
    double seconds[step_stage_count] = {};
    std::int64_t steps = 0;
};

// The engine: owns the mechanical state and runs the named stages of a time step.
class Simulation {
  public:
    Simulation(Particles particles, Walls walls, MechanicsParameters parameters);

    // Bonds every pair whose gap is below `tolerance` (spec section 2). Call once.
    void bond_touching_pairs(double tolerance);

    // Largest stable step for the current bonds and contacts, no safety factor.
    double stable_time_step();
    // The value the last stable_time_step() call returned (the set-up's estimate), 0
    // before any call. For checks that must not recompute it (numerical_guard).
    double stable_time_step_estimate() const { return stable_time_step_estimate_; }
    void set_time_step(double dt) {
        dt_ = dt;
        integration_gains_stale_ = true;
    }
    double time_step() const { return dt_; }

    void step();
    void run(std::int64_t steps);
    // Per-stage wall-clock timers (benchmarks): off by default; switching them on
    // resets them. They only read the clock around each stage.
    void time_stages(bool on) {
        stage_timing_ = on;
        stage_times_ = {};
    }
    const StepStageTimes& stage_times() const { return stage_times_; }

    // Switches the fluid on (spec sections 8-9): from the next step on, every step
    // runs the fluid stage between the force evaluation and the integration. The
    // outline [0, width] x [0, height] decides which side a boundary channel drains to.
    void enable_fluid(const FluidParameters& parameters,
                      std::span<const std::int32_t> borehole_ring, double width, double height);
    // One fluid step of length dt on the skeleton as it is (no mechanics, no forces
    // applied, the mechanical time does not advance): the steady-state phase of the
    // permeability test. The fluid's own clock advances.
    void step_fluid_only(double dt);
    FluidCoupling& fluid() { return fluid_; }
    const FluidCoupling& fluid() const { return fluid_; }

    // The whole mutable state, as plain data (for checkpoints), and back: after
    // restore(state()) the simulation continues bit-identically. restore() checks the
    // records against each other and throws std::invalid_argument when they disagree.
    // A state with the fluid on needs the case's fluid parameters.
    SimulationState state() const;
    void restore(const SimulationState& state, const FluidParameters* fluid = nullptr);

    // Masses and inertias are fixed at construction (the integration gains cache them).
    Particles& particles() { return particles_; }
    const Particles& particles() const { return particles_; }
    const Bonds& bonds() const { return bonds_; }
    // Breaking a bond by hand goes through break_bond(), so that the fluid stage hears
    // of it (it visits only the broken bonds while the contacts stay listed).
    Bonds& bonds() { return bonds_; }
    // Breaks bond k outside the strength test (tests, set-ups): the record becomes a
    // contact of the same pair; no crack is catalogued.
    void break_bond(std::size_t k);
    const Contacts& contacts() const { return contacts_; }
    const WallContacts& wall_contacts() const { return wall_contacts_; }
    Walls& walls() { return walls_; }
    const Walls& walls() const { return walls_; }
    const CrackCatalogue& cracks() const { return cracks_; }
    // What each interaction did in the last step, indexed like bonds(), contacts() and
    // wall_contacts() (springs and dashpots together).
    const std::vector<PairForce>& bond_forces() const { return bond_forces_; }
    const std::vector<PairForce>& contact_forces() const { return contact_forces_; }
    const std::vector<PairForce>& wall_contact_forces() const { return wall_contact_forces_; }
    const MechanicsParameters& parameters() const { return parameters_; }
    // The servo's limits may change between phases of a run (a slow approach while
    // confining, the case's limits afterwards); nothing else of the parameters may.
    void set_servo_parameters(const ServoParameters& servo) { parameters_.servo = servo; }

    // The rotational inertia the spins are integrated with, J + dt D (docs/damping-and-
    // time-step.md; J for the lagged dashpot scheme), as of the last step.
    double integrated_inertia(std::size_t p) const { return dt_ / rotation_gain_.at(p); }

    double time() const { return time_; }
    std::int64_t step_count() const { return step_; }
    std::int64_t neighbour_rebuilds() const { return rebuilds_; }
    std::size_t intact_bond_count() const;
    double kinetic_energy() const;
    // Mean normal stress on a wall: normal force / (length x t), compression positive.
    double wall_stress(WallSide side) const;
    // Length of a wall's contact face: the distance between the walls across it when
    // those are active, otherwise Wall::length.
    double wall_length(WallSide side) const;

  private:
    // The stages of one step, in order.
    void update_neighbours_if_needed();
    PairLoopParticles pair_loop_particles() const;
    void compute_bond_forces();
    void compute_contact_forces();
    void compute_wall_forces();
    void gather_forces();
    void couple_fluid();
    void integrate_particles();
    // The pairwise-implicit scheme's integration: springs' kick, the dashpot sweep, drift.
    void integrate_with_dashpot_sweep();
    void move_walls();
    void record_broken_bonds();

    void rebuild_neighbours();
    void build_bonded_partners();
    void update_integration_gains();
    // The fused bond and contact loops' blocks (mechanics/scatter_blocks.hpp) for
    // `threads` threads (one block when the list is below parallel_min_items), and the
    // union of their halos.
    void build_bond_blocks(std::size_t threads);
    void build_contact_blocks(std::size_t threads);
    void build_gather_halo();

    Particles particles_;
    Walls walls_;
    MechanicsParameters parameters_;
    Bonds bonds_;
    Contacts contacts_;
    WallContacts wall_contacts_;
    // The lists of the last rebuild, merged into the new ones (storage kept).
    Contacts previous_contacts_;
    WallContacts previous_wall_contacts_;
    CrackCatalogue cracks_;
    FluidCoupling fluid_;

    std::vector<PairForce> bond_forces_;
    std::vector<PairForce> contact_forces_;
    std::vector<PairForce> wall_contact_forces_;
    // The pairwise-implicit scheme: each interaction's dashpots as its force evaluation
    // left them (indexed like the forces), and the bonds' parallel sweep order.
    std::vector<DashpotLink> bond_dashpots_;
    std::vector<DashpotLink> contact_dashpots_;
    std::vector<DashpotLink> wall_dashpots_;
    SweepOrder bond_sweep_order_;
    Incidence bond_incidence_;
    // The bond and contact loops' particle blocks, what they were cut for, and the
    // particles the gather sums in full (either loop's halo, increasing).
    ScatterBlocks bond_blocks_;
    std::size_t bond_blocks_threads_ = 0;
    ScatterBlocks contact_blocks_;
    std::size_t contact_blocks_threads_ = 0;
    std::vector<std::int32_t> gather_halo_;
    Incidence contact_incidence_;
    // Sorted bonded partners of every particle (CSR): such pairs never become contacts.
    std::vector<std::int32_t> bonded_offsets_;
    std::vector<std::int32_t> bonded_partners_;

    NeighbourGrid grid_;
    std::vector<std::pair<std::int32_t, std::int32_t>> candidate_pairs_;
    std::vector<Vec2> position_at_rebuild_;
    std::vector<double> wall_position_at_rebuild_;
    bool neighbours_stale_ = true;
    std::vector<std::vector<std::int32_t>> broken_by_thread_;
    // dt / m and dt / (J + dt D) of every particle: the velocity and spin change per
    // unit force and moment (D = 0 for the lagged dashpot scheme). They depend on dt and
    // on the lists of bonds, contacts and wall contacts.
    std::vector<double> translation_gain_;
    std::vector<double> rotation_gain_;
    bool integration_gains_stale_ = true;

    bool stage_timing_ = false;
    StepStageTimes stage_times_;

    double dt_ = 0.0;
    double stable_time_step_estimate_ = 0.0;
    double time_ = 0.0;
    std::int64_t step_ = 0;
    std::int64_t rebuilds_ = 0;
};

} // namespace hfdem
