#include "simulation/simulation.hpp"

#include "core/constants.hpp"
#include "mechanics/bond_law.hpp"
#include "mechanics/contact_law.hpp"
#include "mechanics/spectral_time_step.hpp"
#include "mechanics/stable_time_step.hpp"
#include "mechanics/wall_law.hpp"
#include "simulation/pair_laws.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <omp.h>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace hfdem {

namespace {
// Makes room for n entries with a quarter to spare, so that lists that grow slowly (the
// contacts of a specimen being compressed) do not reallocate at every rebuild.
template <class T> void reserve_with_headroom(std::vector<T>& list, std::size_t n) {
    if (list.capacity() < n)
        list.reserve(n + n / 4);
}

double wall_sign(WallSide side) {
    return (side == WallSide::left || side == WallSide::bottom) ? 1.0 : -1.0;
}
} // namespace

Simulation::Simulation(Particles particles, Walls walls, MechanicsParameters parameters)
    : particles_(std::move(particles)), walls_(walls), parameters_(parameters) {
    bonded_offsets_.assign(particles_.size() + 1, 0);
    bond_incidence_.build(particles_.size(), bonds_); // no bonds until bond_touching_pairs
    contact_incidence_.build(particles_.size(), contacts_);
    build_bond_blocks(1);
    build_contact_blocks(1);
}

void Simulation::bond_touching_pairs(double tolerance) {
    std::vector<std::pair<std::int32_t, std::int32_t>> pairs;
    grid_.find_pairs(particles_.position, particles_.radius, tolerance, pairs);
    bonds_.clear();
    bonds_.reserve(pairs.size());
    for (auto [i, j] : pairs) {
        const auto a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(j);
        const auto springs =
            pair_springs(particles_.radius[a], particles_.radius[b], particles_.mass[a],
                         particles_.mass[b], parameters_.rock, parameters_.damping);
        bonds_.push_back(
            make_bond(i, j, norm(particles_.position[b] - particles_.position[a]), springs));
    }
    bond_incidence_.build(particles_.size(), bonds_);
    bond_sweep_order_.build(particles_.size(), bonds_);
    build_bond_blocks(static_cast<std::size_t>(omp_get_max_threads()));
    bond_forces_.assign(bonds_.size(), PairForce{});
    bond_dashpots_.assign(bonds_.size(), DashpotLink{});
    build_bonded_partners();
    neighbours_stale_ = true;
}

void Simulation::build_bonded_partners() {
    // Sorted partner lists of every bond record, intact or broken: count, prefix-sum,
    // fill, then sort each row.
    const std::size_t n = particles_.size();
    bonded_offsets_.assign(n + 1, 0);
    for (const auto& b : bonds_) {
        ++bonded_offsets_[static_cast<std::size_t>(b.i) + 1];
        ++bonded_offsets_[static_cast<std::size_t>(b.j) + 1];
    }
    for (std::size_t k = 0; k < n; ++k)
        bonded_offsets_[k + 1] += bonded_offsets_[k];
    bonded_partners_.resize(static_cast<std::size_t>(bonded_offsets_[n]));
    std::vector<std::int32_t> cursor(bonded_offsets_.begin(), bonded_offsets_.end() - 1);
    for (const auto& b : bonds_) {
        bonded_partners_[static_cast<std::size_t>(cursor[static_cast<std::size_t>(b.i)]++)] = b.j;
        bonded_partners_[static_cast<std::size_t>(cursor[static_cast<std::size_t>(b.j)]++)] = b.i;
    }
    for (std::size_t k = 0; k < n; ++k)
        std::sort(bonded_partners_.begin() + bonded_offsets_[k],
                  bonded_partners_.begin() + bonded_offsets_[k + 1]);
}

double Simulation::stable_time_step() {
    if (neighbours_stale_)
        rebuild_neighbours();
    std::vector<CouplingStiffness> couplings;
    couplings.reserve(bonds_.size() + contacts_.size() + wall_contacts_.size());
    const auto normal_between = [&](std::int32_t i, std::int32_t j) {
        const Vec2 delta = particles_.position[static_cast<std::size_t>(j)] -
                           particles_.position[static_cast<std::size_t>(i)];
        const double length = norm(delta);
        return length > 0.0 ? (1.0 / length) * delta : Vec2{1.0, 0.0};
    };
    // Each law says what its records couple (mechanics/*_law.hpp).
    for (const auto& b : bonds_)
        couplings.push_back(time_step_coupling(b, normal_between(b.i, b.j)));
    for (const auto& c : contacts_)
        couplings.push_back(time_step_coupling(c, particles_.radius[static_cast<std::size_t>(c.i)],
                                               particles_.radius[static_cast<std::size_t>(c.j)],
                                               normal_between(c.i, c.j)));
    for (const auto& w : wall_contacts_)
        couplings.push_back(
            time_step_coupling(w, particles_.radius[static_cast<std::size_t>(w.particle)]));
    stable_time_step_estimate_ =
        hfdem::stable_time_step(particles_, couplings, parameters_.damping.scheme);
    if (resolved_time_step_estimate(parameters_.step_estimate, parameters_.damping) ==
        TimeStepEstimate::spectral) {
        // The springs' undamped limit: only the pairwise-implicit dashpots in the
        // symmetric sweep keep it (the case schema's rule says so to users; this guards
        // the library's other callers).
        if (!damping_keeps_springs_limit(parameters_.damping))
            throw std::invalid_argument("the spectral step estimate needs the "
                                        "pairwise_implicit dashpot scheme in the symmetric "
                                        "sweep");
        stable_time_step_estimate_ =
            spectral_time_step(particles_, couplings, stable_time_step_estimate_);
    }
    return stable_time_step_estimate_;
}

void Simulation::run(std::int64_t steps) {
    for (std::int64_t k = 0; k < steps; ++k)
        step();
}

void Simulation::step() {
    const auto stage = [this](StepStage which, auto&& run_stage) {
        if (!stage_timing_) {
            run_stage();
            return;
        }
        const auto start = std::chrono::steady_clock::now();
        run_stage();
        stage_times_.seconds[static_cast<std::size_t>(which)] +=
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    stage(StepStage::neighbours, [this] { update_neighbours_if_needed(); });
    stage(StepStage::bonds, [this] { compute_bond_forces(); });
    stage(StepStage::contacts, [this] { compute_contact_forces(); });
    stage(StepStage::wall_forces, [this] { compute_wall_forces(); });
    stage(StepStage::gather, [this] { gather_forces(); });
    stage(StepStage::fluid, [this] { couple_fluid(); });
    stage(StepStage::breakage, [this] { record_broken_bonds(); });
    stage(StepStage::integration, [this] { integrate_particles(); });
    stage(StepStage::wall_motion, [this] { move_walls(); });
    stage_times_.steps += stage_timing_ ? 1 : 0;
    time_ += dt_;
    ++step_;
}

void Simulation::enable_fluid(const FluidParameters& parameters,
                              std::span<const std::int32_t> borehole_ring, double width,
                              double height) {
    if (neighbours_stale_)
        rebuild_neighbours(); // the contacts that touch now are part of the network
    fluid_.start(parameters, particles_, bonds_, contacts_, borehole_ring, width, height,
                 parameters_.rock.thickness);
}

void Simulation::break_bond(std::size_t k) {
    if (k >= bonds_.size())
        throw std::out_of_range("break_bond: no bond " + std::to_string(k));
    if (!bonds_[k].intact)
        return;
    bonds_[k].intact = false;
    const auto index = static_cast<std::int32_t>(k);
    fluid_.note_broken_bonds(std::span<const std::int32_t>(&index, 1));
}

void Simulation::step_fluid_only(double dt) {
    fluid_.step(particles_, bonds_, contacts_, dt, rebuilds_);
}

void Simulation::couple_fluid() {
    // Apertures from this step's spring forces, the pressure update over dt, and the
    // pressure and drag forces (E19, E20) added to the particles before they move.
    if (!fluid_.enabled())
        return;
    for (const auto& broken : broken_by_thread_)
        fluid_.note_broken_bonds(broken);
    fluid_.step(particles_, bonds_, contacts_, dt_, rebuilds_);
    const auto force = fluid_.fluid_force();
    const auto moment = fluid_.fluid_moment();
    for (const std::int32_t q : fluid_.forced_particles()) { // the others have none
        const auto p = static_cast<std::size_t>(q);
        particles_.force[p] += force[p];
        particles_.moment[p] += moment[p];
    }
}

void Simulation::update_neighbours_if_needed() {
    if (!neighbours_stale_) {
        const double half_skin = 0.5 * parameters_.neighbour_skin;
        for (int k = 0; k < 4; ++k)
            if (walls_.wall[static_cast<std::size_t>(k)].active &&
                std::abs(walls_.wall[static_cast<std::size_t>(k)].position -
                         wall_position_at_rebuild_[static_cast<std::size_t>(k)]) > half_skin)
                neighbours_stale_ = true;
    }
    if (neighbours_stale_)
        rebuild_neighbours();
}

void Simulation::rebuild_neighbours() {
    ++rebuilds_;
    const std::size_t n = particles_.size();
    grid_.find_pairs(particles_.position, particles_.radius, parameters_.neighbour_skin,
                     candidate_pairs_);

    // New contact list, sorted by (i, j); carry the history of pairs already listed.
    Contacts& previous = previous_contacts_; // storage reused from rebuild to rebuild
    previous.swap(contacts_);
    contacts_.clear();
    // Every list indexed like the contacts gets room for all candidates at once.
    reserve_with_headroom(contacts_, candidate_pairs_.size());
    reserve_with_headroom(contact_forces_, candidate_pairs_.size());
    reserve_with_headroom(contact_dashpots_, candidate_pairs_.size());
    reserve_with_headroom(contact_incidence_.entries, 2 * candidate_pairs_.size());
    std::size_t old = 0;
    for (auto [i, j] : candidate_pairs_) {
        const auto row_begin =
            bonded_partners_.begin() + bonded_offsets_[static_cast<std::size_t>(i)];
        const auto row_end =
            bonded_partners_.begin() + bonded_offsets_[static_cast<std::size_t>(i) + 1];
        if (std::binary_search(row_begin, row_end, j))
            continue; // bonded (or once bonded): the bond record carries the pair
        while (old < previous.size() &&
               std::make_pair(previous[old].i, previous[old].j) < std::make_pair(i, j))
            ++old;
        if (old < previous.size() && previous[old].i == i && previous[old].j == j) {
            contacts_.push_back(previous[old]);
            continue;
        }
        const auto a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(j);
        const auto springs =
            pair_springs(particles_.radius[a], particles_.radius[b], particles_.mass[a],
                         particles_.mass[b], parameters_.rock, parameters_.damping);
        Contact c;
        c.i = i;
        c.j = j;
        c.normal_stiffness = springs.normal_stiffness;
        c.shear_stiffness = springs.shear_stiffness;
        c.normal_damping = springs.normal_damping;
        c.shear_damping = springs.shear_damping;
        c.width = springs.width;
        contacts_.push_back(c);
    }
    contact_incidence_.build(n, contacts_);
    build_contact_blocks(static_cast<std::size_t>(omp_get_max_threads()));
    contact_forces_.resize(contacts_.size());
    contact_dashpots_.resize(contacts_.size());

    // Wall candidates, sorted by (particle, side), history carried the same way.
    WallContacts& previous_walls = previous_wall_contacts_;
    previous_walls.swap(wall_contacts_);
    wall_contacts_.clear();
    reserve_with_headroom(wall_contacts_, previous_walls.size() + 1);
    std::size_t old_wall = 0;
    for (std::size_t p = 0; p < n; ++p) {
        for (WallSide side : all_wall_sides) {
            const Wall& wall = walls_[side];
            if (!wall.active)
                continue;
            if (distance_from_wall(side, wall, particles_.position[p]) >=
                particles_.radius[p] + parameters_.neighbour_skin)
                continue;
            const auto key = std::make_pair(static_cast<std::int32_t>(p), static_cast<int>(side));
            while (old_wall < previous_walls.size() &&
                   std::make_pair(previous_walls[old_wall].particle,
                                  static_cast<int>(previous_walls[old_wall].side)) < key)
                ++old_wall;
            if (old_wall < previous_walls.size() &&
                previous_walls[old_wall].particle == key.first &&
                previous_walls[old_wall].side == side) {
                wall_contacts_.push_back(previous_walls[old_wall]);
                continue;
            }
            wall_contacts_.push_back(make_wall_contact(static_cast<int>(p), side,
                                                       particles_.mass[p], parameters_.rock,
                                                       parameters_.wall, parameters_.damping));
        }
    }
    reserve_with_headroom(wall_contact_forces_, wall_contacts_.size());
    reserve_with_headroom(wall_dashpots_, wall_contacts_.size());
    wall_contact_forces_.resize(wall_contacts_.size());
    wall_dashpots_.resize(wall_contacts_.size());

    position_at_rebuild_ = particles_.position;
    wall_position_at_rebuild_.resize(4);
    for (std::size_t k = 0; k < 4; ++k)
        wall_position_at_rebuild_[k] = walls_.wall[k].position;
    neighbours_stale_ = false;
    integration_gains_stale_ = true; // the dashpot bound D follows the lists
}

void Simulation::update_integration_gains() {
    // Semi-implicit dashpots (docs/damping-and-time-step.md). The generalized dashpot
    // force is -C v with C = sum_c c a_c a_c^T (a_c . v the dashpot's rate, v_n or v_s of
    // E13). By Cauchy-Schwarz, (a_c . v)^2 <= f_t (a_c^trans . v)^2 + f_r (a_c^spin . v)^2
    // (dashpot_split), so C <= C_t + C_r: the normal and f_t x shear dashpots on the
    // translations alone, and f_r x the shear dashpots on the spins alone. The
    // translations keep the lagged velocity (linear momentum stays exact; their limit is
    // in stable_time_step). The spins take their own share on the new spin,
    // (J_i + dt D_i)(w+ - w-) = dt M_i(x, v-), with D_i = sum_c f_r C_s l_i^2 the
    // diagonal of C_r: 2 diag(C_r) - C_r is positive semi-definite (a sum of c b b^T,
    // b = a with the partner's part negated), which makes the spin dashpots stable at any
    // dt. l_i bounds the lever of every state of the record (the bond's d / 2 within 1 %,
    // the contact's r_i - overlap / 2). D depends only on the records, not on the motion,
    // so it is the same after a restore.
    const std::size_t n = particles_.size();
    rotation_gain_.assign(n, 0.0);
    const auto add = [&](std::int32_t particle, double normal_damping, double shear_damping,
                         double lever) {
        rotation_gain_[static_cast<std::size_t>(particle)] +=
            dashpot_split(normal_damping, shear_damping).spin * shear_damping * lever * lever;
    };
    if (parameters_.damping.scheme == DashpotScheme::semi_implicit) {
        constexpr double bond_lever_margin = 1.01;
        for (const auto& b : bonds_) {
            const double half = 0.5 * bond_lever_margin * b.rest_distance;
            add(b.i, b.normal_damping, b.shear_damping,
                std::max(half, particles_.radius[static_cast<std::size_t>(b.i)]));
            add(b.j, b.normal_damping, b.shear_damping,
                std::max(half, particles_.radius[static_cast<std::size_t>(b.j)]));
        }
        for (const auto& c : contacts_) {
            add(c.i, c.normal_damping, c.shear_damping,
                particles_.radius[static_cast<std::size_t>(c.i)]);
            add(c.j, c.normal_damping, c.shear_damping,
                particles_.radius[static_cast<std::size_t>(c.j)]);
        }
        for (const auto& w : wall_contacts_)
            add(w.particle, w.normal_damping, w.shear_damping,
                particles_.radius[static_cast<std::size_t>(w.particle)]);
    }
    translation_gain_.resize(n);
    for (std::size_t p = 0; p < n; ++p) {
        translation_gain_[p] = dt_ / particles_.mass[p];
        rotation_gain_[p] = dt_ / (particles_.inertia[p] + dt_ * rotation_gain_[p]);
    }
    integration_gains_stale_ = false;
}

PairLoopParticles Simulation::pair_loop_particles() const {
    return {particles_.position.data(), particles_.velocity.data(), particles_.spin.data(),
            particles_.radius.data()};
}

void Simulation::compute_bond_forces() {
    const auto thread_count = static_cast<std::size_t>(omp_get_max_threads());
    if (broken_by_thread_.size() != thread_count)
        broken_by_thread_.assign(thread_count, {});
    const BondPairLaw law{{parameters_.rock.tensile_strength, parameters_.rock.shear_strength},
                          parameters_.rock.thickness,
                          parameters_.rock.friction,
                          dt_};
    // The pairwise-implicit scheme defers the dashpots to the sweep (null otherwise).
    const bool deferred = parameters_.damping.scheme == DashpotScheme::pairwise_implicit;
    // The per-particle sums are fused into the loop: one block per thread (one block when
    // the loop runs serially), cut again when the thread count changes.
    if (thread_count != bond_blocks_threads_)
        build_bond_blocks(thread_count);
    evaluate_pairs_scattered(
        law, pair_loop_particles(), std::span<Bond>(bonds_), bond_forces_.data(),
        deferred ? bond_dashpots_.data() : nullptr, &broken_by_thread_, bond_blocks_,
        {particles_.force.data(), particles_.moment.data()}, parameters_.parallel_min_items);
}

void Simulation::build_bond_blocks(std::size_t threads) {
    const std::size_t blocks =
        static_cast<std::int64_t>(bonds_.size()) >= parameters_.parallel_min_items ? threads : 1;
    bond_blocks_.build(particles_.size(), bonds_, bond_incidence_, blocks);
    bond_blocks_threads_ = threads;
    build_gather_halo();
}

void Simulation::compute_contact_forces() {
    const ContactPairLaw law{parameters_.rock.friction, dt_};
    const bool deferred = parameters_.damping.scheme == DashpotScheme::pairwise_implicit;
    // Added onto the bond loop's sums, in blocks of their own (cut with the list).
    const auto thread_count = static_cast<std::size_t>(omp_get_max_threads());
    if (thread_count != contact_blocks_threads_)
        build_contact_blocks(thread_count);
    evaluate_pairs_scattered(
        law, pair_loop_particles(), std::span<Contact>(contacts_), contact_forces_.data(),
        deferred ? contact_dashpots_.data() : nullptr, nullptr, contact_blocks_,
        {particles_.force.data(), particles_.moment.data(), false}, parameters_.parallel_min_items);
}

void Simulation::build_contact_blocks(std::size_t threads) {
    const std::size_t blocks =
        static_cast<std::int64_t>(contacts_.size()) >= parameters_.parallel_min_items ? threads : 1;
    contact_blocks_.build(particles_.size(), contacts_, contact_incidence_, blocks);
    contact_blocks_threads_ = threads;
    build_gather_halo();
}

void Simulation::build_gather_halo() {
    // Every particle that either loop may have summed incompletely or out of order.
    gather_halo_.reserve(particles_.size());
    gather_halo_.clear();
    std::set_union(bond_blocks_.halo.begin(), bond_blocks_.halo.end(), contact_blocks_.halo.begin(),
                   contact_blocks_.halo.end(), std::back_inserter(gather_halo_));
}

void Simulation::compute_wall_forces() {
    for (auto& wall : walls_.wall) {
        wall.normal_force = 0.0;
        wall.shear_force = 0.0;
    }
    const double friction = parameters_.wall.friction;
    const bool deferred = parameters_.damping.scheme == DashpotScheme::pairwise_implicit;
    for (std::size_t k = 0; k < wall_contacts_.size(); ++k) {
        WallContact& c = wall_contacts_[k];
        const auto p = static_cast<std::size_t>(c.particle);
        Wall& wall = walls_[c.side];
        const Vec2 normal = inward_normal(c.side);
        const double overlap =
            particles_.radius[p] - distance_from_wall(c.side, wall, particles_.position[p]);
        const Vec2 wall_velocity = wall.inward_velocity * normal;
        const PairForce f = evaluate_wall_contact(
            c, overlap, normal, particles_.velocity[p] - wall_velocity, particles_.spin[p],
            particles_.radius[p], friction, dt_, deferred ? &wall_dashpots_[k] : nullptr);
        wall_contact_forces_[k] = f;
        wall.normal_force += dot(f.force_on_j, normal);
        wall.shear_force += dot(f.force_on_j, perp(normal));
    }
}

void Simulation::gather_forces() {
    // The bond loop has set every particle's force and moment to its bonds' sum and the
    // contact loop has added its contacts, each in the Incidence table's order, but for
    // the halo particles of their blocks (mechanics/scatter_blocks.hpp): those are
    // summed here in full from the tables; then the wall contacts are added in list
    // order. Each particle's sum is thus, term by term, bonds as j, bonds as i, contacts
    // as j, contacts as i, wall contacts, whatever the number of threads.
    const auto halo_count = static_cast<std::int64_t>(gather_halo_.size());
    // Restrict pointers, as in compute_bond_forces: the sums written alias no table.
    Vec2* __restrict force_out = particles_.force.data();
    double* __restrict moment_out = particles_.moment.data();
    const std::int32_t* __restrict halo = gather_halo_.data();
    const Incidence& bond_table = bond_incidence_;
    const Incidence& contact_table = contact_incidence_;
    const PairForce* __restrict bond_forces = bond_forces_.data();
    const PairForce* __restrict contact_forces = contact_forces_.data();
#pragma omp parallel for schedule(static) if (halo_count >= parameters_.parallel_min_items)
    for (std::int64_t q = 0; q < halo_count; ++q) {
        const auto p = static_cast<std::size_t>(halo[q]);
        Vec2 force{};
        double moment = 0.0;
        add_incident_forces(bond_table, bond_forces, p, force, moment);
        add_incident_forces(contact_table, contact_forces, p, force, moment);
        force_out[p] = force;
        moment_out[p] = moment;
    }
    Particles& P = particles_;
    // Wall contacts are few (the specimen's perimeter): add them in list order.
    for (std::size_t k = 0; k < wall_contacts_.size(); ++k) {
        const auto p = static_cast<std::size_t>(wall_contacts_[k].particle);
        P.force[p] += wall_contact_forces_[k].force_on_j;
        P.moment[p] += wall_contact_forces_[k].moment_j;
    }
}

void Simulation::integrate_particles() {
    // Leapfrog (central difference): the velocities are those of the half step. The
    // dashpots above used the lagged ones v(n - 1/2); the gains move each particle's own
    // share onto v(n + 1/2) in the semi-implicit scheme (update_integration_gains).
    if (integration_gains_stale_)
        update_integration_gains();
    if (parameters_.damping.scheme == DashpotScheme::pairwise_implicit) {
        integrate_with_dashpot_sweep();
        return;
    }
    const auto n = static_cast<std::int64_t>(particles_.size());
    Particles& P = particles_;
    const double dt = dt_;
    const double limit = 0.25 * parameters_.neighbour_skin * parameters_.neighbour_skin;
    double max_drift = 0.0;
#pragma omp parallel for schedule(static)                                                          \
    reduction(max                                                                                  \
              : max_drift) if (n >= parameters_.parallel_min_items)
    for (std::int64_t q = 0; q < n; ++q) {
        const auto p = static_cast<std::size_t>(q);
        P.velocity[p] += translation_gain_[p] * P.force[p];
        P.spin[p] += rotation_gain_[p] * P.moment[p];
        P.position[p] += dt * P.velocity[p];
        P.rotation[p] += dt * P.spin[p];
        max_drift = std::max(max_drift, norm_squared(P.position[p] - position_at_rebuild_[p]));
    }
    if (max_drift > limit)
        neighbours_stale_ = true;
}

void Simulation::integrate_with_dashpot_sweep() {
    // Shardlow's splitting (docs/damping-and-time-step.md): the springs' (and the fluid's)
    // forces give v* = v(n-1/2) + dt F / m; each pair's dashpots are then applied by
    // backward Euler on the pair alone, pair after pair (the bonds in blocks of
    // consecutive bonds, each block in list order, colour by colour: the blocks of one
    // colour share no particle, so the threads never touch the same particle and the
    // result does not depend on their number; then the touching contacts and the wall
    // contacts in list order); the positions move with the result, v(n+1/2).
    // The symmetric sweep runs that order and then its exact reverse, each pass taking the
    // square root of the pair's backward-Euler factor: each pair's update is self-adjoint
    // in the mass inner product, so the palindrome is too, and the step is stable up to
    // the springs' own limit (a single pass is not).
    const auto n = static_cast<std::int64_t>(particles_.size());
    Vec2* __restrict velocity = particles_.velocity.data();
    double* __restrict spin = particles_.spin.data();
    Vec2* __restrict position = particles_.position.data();
    double* __restrict rotation = particles_.rotation.data();
    const Vec2* __restrict force = particles_.force.data();
    const double* __restrict moment = particles_.moment.data();
    const double* __restrict gain_t = translation_gain_.data();
    const double* __restrict gain_r = rotation_gain_.data();
    const Vec2* __restrict reference = position_at_rebuild_.data();
    DashpotLink* __restrict bond_links = bond_dashpots_.data();
    PairForce* __restrict bond_forces = bond_forces_.data();
    const SweepOrder& sweep = bond_sweep_order_;
    const std::int32_t* __restrict blocks = sweep.blocks.data();
    const SweepOrder::Entry* __restrict order = sweep.order.data();
    const std::size_t colours = sweep.colour_count();
    const double dt = dt_;
    const double limit = 0.25 * parameters_.neighbour_skin * parameters_.neighbour_skin;
    const bool symmetric = parameters_.damping.sweep == DashpotSweep::symmetric;
    // One pass over the pairs, its kind a template argument so that the pair update
    // inlines: over the whole step, or one of the symmetric sweep's two halves (each pass
    // adds its forces, impulse / dt, to the step's dashpot forces).
    const auto pass = [&]<DashpotPass Pass>(std::integral_constant<DashpotPass, Pass>) {
        constexpr bool reverse = Pass == DashpotPass::second_half; // the palindrome's half
        const auto apply_pair = [&](std::int32_t a, std::int32_t b, DashpotLink& link,
                                    PairForce& out) {
            if (link.normal_damping == 0.0 && link.shear_damping == 0.0)
                return;
            const auto i = static_cast<std::size_t>(a), j = static_cast<std::size_t>(b);
            const PairForce f =
                apply_pair_dashpots<Pass>(link, {gain_t[i], gain_r[i]}, {gain_t[j], gain_r[j]},
                                          velocity[i], velocity[j], spin[i], spin[j]);
            out.force_on_j += f.force_on_j;
            out.moment_i += f.moment_i;
            out.moment_j += f.moment_j;
        };
        const auto apply_wall = [&](std::size_t k) {
            DashpotLink& link = wall_dashpots_[k];
            if (link.normal_damping == 0.0 && link.shear_damping == 0.0)
                return;
            const WallContact& c = wall_contacts_[k];
            const auto p = static_cast<std::size_t>(c.particle);
            Wall& wall = walls_[c.side];
            const Vec2 normal = inward_normal(c.side);
            const PairForce f = apply_wall_dashpots<Pass>(
                link, {gain_t[p], gain_r[p]}, wall.inward_velocity * normal, velocity[p], spin[p]);
            wall_contact_forces_[k].force_on_j += f.force_on_j;
            wall_contact_forces_[k].moment_j += f.moment_j;
            wall.normal_force += dot(f.force_on_j, normal);
            wall.shear_force += dot(f.force_on_j, perp(normal));
        };
        const auto sweep_block = [&](std::int32_t block) {
            const std::int32_t begin = sweep.block_begin(block), end = sweep.block_end(block);
            if constexpr (reverse) {
                for (std::int32_t q = end; q-- > begin;)
                    apply_pair(order[q].i, order[q].j, bond_links[order[q].pair],
                               bond_forces[order[q].pair]);
            } else {
                for (std::int32_t q = begin; q < end; ++q)
                    apply_pair(order[q].i, order[q].j, bond_links[order[q].pair],
                               bond_forces[order[q].pair]);
            }
        };
        // The bonds' colours in parallel (any order of the blocks within a colour gives the
        // same result), and the serial part: the left-over blocks, the contacts, the walls;
        // the reverse pass runs all of it backwards.
        const auto sweep_colour = [&](std::size_t c) {
            const std::int64_t begin = sweep.colour_offsets[c];
            const std::int64_t end = sweep.colour_offsets[c + 1];
#pragma omp for schedule(static)
            for (std::int64_t q = begin; q < end; ++q)
                sweep_block(blocks[q]);
        };
        const auto sweep_serial = [&] {
#pragma omp single
            {
                if constexpr (reverse) {
                    for (std::size_t k = wall_contacts_.size(); k-- > 0;)
                        apply_wall(k);
                    for (std::size_t k = contacts_.size(); k-- > 0;)
                        apply_pair(contacts_[k].i, contacts_[k].j, contact_dashpots_[k],
                                   contact_forces_[k]);
                    for (std::size_t b = sweep.serial.size(); b-- > 0;)
                        sweep_block(sweep.serial[b]);
                } else {
                    for (const std::int32_t block : sweep.serial)
                        sweep_block(block);
                    for (std::size_t k = 0; k < contacts_.size(); ++k)
                        apply_pair(contacts_[k].i, contacts_[k].j, contact_dashpots_[k],
                                   contact_forces_[k]);
                    for (std::size_t k = 0; k < wall_contacts_.size(); ++k)
                        apply_wall(k);
                }
            }
        };
        if constexpr (reverse) {
            sweep_serial();
            for (std::size_t c = colours; c-- > 0;)
                sweep_colour(c);
        } else {
            for (std::size_t c = 0; c < colours; ++c)
                sweep_colour(c);
            sweep_serial();
        }
    };
    double max_drift = 0.0;
#pragma omp parallel if (n >= parameters_.parallel_min_items)
    {
#pragma omp for schedule(static)
        for (std::int64_t q = 0; q < n; ++q) {
            velocity[q] += gain_t[q] * force[q];
            spin[q] += gain_r[q] * moment[q];
        }
        if (symmetric) {
            pass(std::integral_constant<DashpotPass, DashpotPass::first_half>{});
            pass(std::integral_constant<DashpotPass, DashpotPass::second_half>{});
        } else {
            pass(std::integral_constant<DashpotPass, DashpotPass::whole_step>{});
        }
#pragma omp for schedule(static) reduction(max : max_drift)
        for (std::int64_t q = 0; q < n; ++q) {
            position[q] += dt * velocity[q];
            rotation[q] += dt * spin[q];
            max_drift = std::max(max_drift, norm_squared(position[q] - reference[q]));
        }
    }
    if (max_drift > limit)
        neighbours_stale_ = true;
}

void Simulation::move_walls() {
    const double t = parameters_.rock.thickness;
    for (WallSide side : all_wall_sides) {
        Wall& wall = walls_[side];
        if (!wall.active || wall.control == WallControl::fixed)
            continue;
        if (wall.control == WallControl::servo) {
            // Controlled on the spring forces: the dashpot force follows the wall's own
            // velocity within the step, and fed back it makes the loop oscillate.
            double stiffness = 0.0, spring_force = 0.0;
            for (const auto& c : wall_contacts_)
                if (c.side == side && c.normal_force > 0.0) {
                    stiffness += c.normal_stiffness;
                    spring_force += c.normal_force;
                }
            const double spring_stress = spring_force / (wall_length(side) * t);
            wall.inward_velocity =
                servo_inward_velocity(wall.target_stress, spring_stress, stiffness,
                                      wall_length(side), t, dt_, parameters_.servo);
        }
        wall.position += wall_sign(side) * wall.inward_velocity * dt_;
    }
}

void Simulation::record_broken_bonds() {
    const double t = parameters_.rock.thickness;
    for (auto& broken : broken_by_thread_) {
        for (std::int32_t k : broken) {
            Bond& bond = bonds_[static_cast<std::size_t>(k)];
            const auto i = static_cast<std::size_t>(bond.i), j = static_cast<std::size_t>(bond.j);
            const BondStress stress = bond_stress(bond, t);
            const Vec2 delta = particles_.position[j] - particles_.position[i];
            const double ri = particles_.radius[i], rj = particles_.radius[j];
            Crack crack;
            crack.step = step_;
            crack.time = time_;
            crack.position = particles_.position[i] + (ri / (ri + rj)) * delta;
            double angle = std::atan2(delta.y, delta.x) + 0.5 * pi;
            angle = std::fmod(angle + 2.0 * pi, pi);
            crack.orientation = angle;
            crack.length = bond.width;
            crack.criterion = *failure_criterion(
                bond.normal_force, bond.shear_force, bond_area(bond, t),
                {parameters_.rock.tensile_strength, parameters_.rock.shear_strength});
            crack.mode = classify_crack(stress.normal, stress.shear);
            crack.normal_stress = stress.normal;
            crack.shear_stress = stress.shear;
            crack.energy = crack_energy(bond.normal_force, bond.shear_force, bond.normal_stiffness,
                                        bond.shear_stiffness);
            crack.particle_i = bond.i;
            crack.particle_j = bond.j;
            crack.bond = k;
            // The fluid stage of this step has run: its borehole pressure is this step's.
            crack.borehole_pressure = fluid_.enabled() ? fluid_.borehole_pressure() : 0.0;
            cracks_.push_back(crack);
            // From now on the record is a frictional contact with fresh history.
            bond.shear_force = 0.0;
            bond.normal_force = 0.0;
            bond.moment = 0.0;
        }
        broken.clear();
    }
}

std::size_t Simulation::intact_bond_count() const {
    return static_cast<std::size_t>(
        std::count_if(bonds_.begin(), bonds_.end(), [](const Bond& b) { return b.intact; }));
}

double Simulation::kinetic_energy() const {
    double energy = 0.0;
    for (std::size_t p = 0; p < particles_.size(); ++p)
        energy += 0.5 * particles_.mass[p] * norm_squared(particles_.velocity[p]) +
                  0.5 * particles_.inertia[p] * particles_.spin[p] * particles_.spin[p];
    return energy;
}

double Simulation::wall_length(WallSide side) const {
    const bool vertical = side == WallSide::left || side == WallSide::right;
    const Wall& a = walls_[vertical ? WallSide::bottom : WallSide::left];
    const Wall& b = walls_[vertical ? WallSide::top : WallSide::right];
    if (a.active && b.active)
        return b.position - a.position;
    return walls_[side].length;
}

double Simulation::wall_stress(WallSide side) const {
    return walls_[side].normal_force / (wall_length(side) * parameters_.rock.thickness);
}

} // namespace hfdem
