// Simulation::state() and Simulation::restore(): the engine's state as plain data and
// back, for checkpoints. Kept apart from the stages of a step (simulation.cpp).
#include "simulation/simulation.hpp"

#include <algorithm>
#include <fmt/format.h>
#include <omp.h>
#include <stdexcept>
#include <string>
#include <utility>

namespace hfdem {

namespace {

[[noreturn]] void inconsistent(const std::string& what) {
    throw std::invalid_argument("inconsistent simulation state: " + what);
}

void check_particle(std::int32_t id, std::size_t n, const char* record, std::size_t k) {
    if (id < 0 || static_cast<std::size_t>(id) >= n)
        inconsistent(fmt::format("{} {} names particle {}, but there are {}", record, k, id, n));
}

void check_particles(const Particles& p) {
    const std::size_t n = p.size();
    if (p.position.size() != n || p.velocity.size() != n || p.force.size() != n ||
        p.mass.size() != n || p.inertia.size() != n || p.rotation.size() != n ||
        p.spin.size() != n || p.moment.size() != n)
        inconsistent("the particle arrays differ in length");
}

void check_records(const SimulationState& s) {
    const std::size_t n = s.particles.size();
    for (std::size_t k = 0; k < s.bonds.size(); ++k) {
        check_particle(s.bonds[k].i, n, "bond", k);
        check_particle(s.bonds[k].j, n, "bond", k);
        if (s.bonds[k].i == s.bonds[k].j)
            inconsistent(fmt::format("bond {} joins particle {} to itself", k, s.bonds[k].i));
    }
    for (std::size_t k = 0; k < s.contacts.size(); ++k) {
        const Contact& c = s.contacts[k];
        check_particle(c.i, n, "contact", k);
        check_particle(c.j, n, "contact", k);
        if (c.i >= c.j)
            inconsistent(fmt::format("contact {} is not ordered (i = {} >= j = {})", k, c.i, c.j));
        // The rebuild merges the new candidates with this list: it must be sorted.
        if (k > 0 &&
            std::make_pair(s.contacts[k - 1].i, s.contacts[k - 1].j) >= std::make_pair(c.i, c.j))
            inconsistent(fmt::format("the contact list is not sorted at {}", k));
    }
    for (std::size_t k = 0; k < s.wall_contacts.size(); ++k) {
        const WallContact& c = s.wall_contacts[k];
        check_particle(c.particle, n, "wall contact", k);
        if (k > 0 && std::make_pair(s.wall_contacts[k - 1].particle,
                                    static_cast<int>(s.wall_contacts[k - 1].side)) >=
                         std::make_pair(c.particle, static_cast<int>(c.side)))
            inconsistent(fmt::format("the wall-contact list is not sorted at {}", k));
    }
    for (std::size_t k = 0; k < s.cracks.size(); ++k) {
        const Crack& c = s.cracks[k];
        check_particle(c.particle_i, n, "crack", k);
        check_particle(c.particle_j, n, "crack", k);
        if (c.bond < 0 || static_cast<std::size_t>(c.bond) >= s.bonds.size())
            inconsistent(
                fmt::format("crack {} names bond {}, but there are {}", k, c.bond, s.bonds.size()));
    }
    // A pair has one record: a bonded (or once bonded) pair is never a contact.
    std::vector<std::pair<std::int32_t, std::int32_t>> bonded;
    bonded.reserve(s.bonds.size());
    for (const Bond& b : s.bonds)
        bonded.emplace_back(std::min(b.i, b.j), std::max(b.i, b.j));
    std::sort(bonded.begin(), bonded.end());
    for (std::size_t k = 0; k < s.contacts.size(); ++k)
        if (std::binary_search(bonded.begin(), bonded.end(),
                               std::make_pair(s.contacts[k].i, s.contacts[k].j)))
            inconsistent(fmt::format("contact {} joins the bonded pair ({}, {})", k,
                                     s.contacts[k].i, s.contacts[k].j));
    if (s.bond_forces.size() != s.bonds.size() || s.contact_forces.size() != s.contacts.size() ||
        s.wall_contact_forces.size() != s.wall_contacts.size())
        inconsistent("the interaction forces do not match the interaction records in number");
    if (!s.position_at_rebuild.empty() && s.position_at_rebuild.size() != n)
        inconsistent("the rebuild positions do not match the particles in number");
    if (!s.wall_position_at_rebuild.empty() && s.wall_position_at_rebuild.size() != 4)
        inconsistent("there are not four rebuild wall positions");
    if (!s.neighbours_stale &&
        (s.position_at_rebuild.empty() || s.wall_position_at_rebuild.empty()))
        inconsistent("the neighbour list is marked current but was never built");
}

} // namespace

SimulationState Simulation::state() const {
    SimulationState s;
    s.particles = particles_;
    s.walls = walls_;
    s.bonds = bonds_;
    s.contacts = contacts_;
    s.wall_contacts = wall_contacts_;
    s.cracks = cracks_;
    s.bond_forces = bond_forces_;
    s.contact_forces = contact_forces_;
    s.wall_contact_forces = wall_contact_forces_;
    s.position_at_rebuild = position_at_rebuild_;
    s.wall_position_at_rebuild = wall_position_at_rebuild_;
    s.neighbours_stale = neighbours_stale_;
    s.neighbour_rebuilds = rebuilds_;
    s.time_step = dt_;
    s.stable_time_step_estimate = stable_time_step_estimate_;
    s.time = time_;
    s.step = step_;
    s.fluid = fluid_.state();
    return s;
}

void Simulation::restore(const SimulationState& s, const FluidParameters* fluid) {
    if (s.fluid.enabled && fluid == nullptr)
        inconsistent("the state has a fluid but no fluid parameters were given");
    // Checked before anything is replaced: a refused state leaves the simulation as it was.
    check_particles(s.particles);
    check_records(s);
    // The fluid part is rebuilt first, into its own object: if it is refused, nothing
    // has been replaced yet.
    FluidCoupling restored_fluid;
    if (s.fluid.enabled)
        restored_fluid.restore(*fluid, s.fluid, s.particles, s.bonds, s.contacts,
                               parameters_.rock.thickness);

    particles_ = s.particles;
    walls_ = s.walls;
    bonds_ = s.bonds;
    contacts_ = s.contacts;
    wall_contacts_ = s.wall_contacts;
    cracks_ = s.cracks;
    bond_forces_ = s.bond_forces;
    contact_forces_ = s.contact_forces;
    wall_contact_forces_ = s.wall_contact_forces;
    position_at_rebuild_ = s.position_at_rebuild;
    wall_position_at_rebuild_ = s.wall_position_at_rebuild;
    neighbours_stale_ = s.neighbours_stale;
    rebuilds_ = s.neighbour_rebuilds;
    integration_gains_stale_ = true;
    dt_ = s.time_step;
    stable_time_step_estimate_ = s.stable_time_step_estimate;
    time_ = s.time;
    step_ = s.step;
    for (auto& broken : broken_by_thread_)
        broken.clear();

    // The derived tables, from the records, as bond_touching_pairs and
    // rebuild_neighbours build them.
    const std::size_t n = particles_.size();
    bond_incidence_.build(n, bonds_);
    bond_sweep_order_.build(n, bonds_);
    build_bond_blocks(static_cast<std::size_t>(omp_get_max_threads()));
    bond_dashpots_.assign(bonds_.size(), DashpotLink{});
    contact_dashpots_.assign(contacts_.size(), DashpotLink{});
    wall_dashpots_.assign(wall_contacts_.size(), DashpotLink{});
    contact_incidence_.build(n, contacts_);
    build_contact_blocks(static_cast<std::size_t>(omp_get_max_threads()));
    build_bonded_partners();
    fluid_ = std::move(restored_fluid);
}

} // namespace hfdem
