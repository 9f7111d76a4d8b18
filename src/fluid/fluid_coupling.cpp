#include "fluid/fluid_coupling.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

namespace hfdem {

namespace {

std::size_t at(std::int32_t i) {
    return static_cast<std::size_t>(i);
}

// Spec section 8: adjoining when bonded or touching (gap <= 0); stays so while the gap
// is below g_s; once past g_s only contact makes it adjoin again. In squared distances
// (an intact bond needs none).
bool adjoins(bool bonded, bool was_adjoining, double distance_squared, double reach,
             double separation_limit) {
    if (bonded || distance_squared <= reach * reach)
        return true;
    const double stay = reach + separation_limit;
    return was_adjoining && distance_squared < stay * stay;
}

// The resolution of the capacity change counter: the power of two 2^-53 of the
// specimen's volume rounded up to a power of two, so that the counter sums exactly while
// it stays below that volume (domain_inventory.hpp, quantised_capacity).
double capacity_quantum(double width, double height, double thickness) {
    return std::ldexp(1.0, std::ilogb(width * height * thickness) + 1 - 53);
}

// The multi-rate flow needs an interval of at least one step, and a flow that is stable
// over the interval's length: the implicit scheme (the explicit one is stable only below
// V_r / (K_f sum C), which a k times longer step would exceed k times sooner).
void check_flow_interval(const FluidParameters& parameters) {
    if (parameters.flow_interval_steps < 1)
        throw std::invalid_argument("FluidCoupling: flow_interval_steps must be at least 1");
    if (parameters.flow_interval_steps > 1 &&
        parameters.solver.scheme != FluidScheme::implicit_euler)
        throw std::invalid_argument(
            "FluidCoupling: flow_interval_steps > 1 needs the implicit scheme");
}

} // namespace

void FluidCoupling::start(const FluidParameters& parameters, const Particles& particles,
                          Bonds& bonds, Contacts& contacts,
                          std::span<const std::int32_t> borehole_ring, double width, double height,
                          double thickness) {
    if (!(parameters.separation_limit >= 0.0) || !(thickness > 0.0) || !(width > 0.0) ||
        !(height > 0.0))
        throw std::invalid_argument("FluidCoupling::start: bad separation limit or outline");
    check_flow_interval(parameters);
    parameters_ = parameters;
    solver_ = PressureSolver(parameters.solver);
    width_ = width;
    height_ = height;
    thickness_ = thickness;
    borehole_ring_.assign(borehole_ring.begin(), borehole_ring.end());
    time_ = 0.0;
    statistics_ = {};
    for (Bond& b : bonds)
        b.adjoining = false;
    for (Contact& c : contacts)
        c.adjoining = false;
    list_broken_bonds(bonds);
    collect_adjoining(particles, bonds, contacts);
    rebuild_network(particles.position, particles.radius);

    network_.update_areas(particles.position);
    const auto domains = static_cast<std::size_t>(network_.domain_count());
    domain_volume_scratch_.resize(domains);
    for (std::size_t d = 0; d < domains; ++d)
        domain_volume_scratch_[d] = network_.domains()[d].area * thickness_;
    inventory_.initialise(domain_volume_scratch_, parameters_.inventory,
                          parameters_.fluid.bulk_modulus);
    const std::int32_t hole = network_.borehole_domain();
    if (!borehole_ring_.empty() && hole >= 0) {
        const double solid =
            domain_solid_area(network_, hole, particles.position, particles.radius) * thickness_;
        inventory_.make_open_cavity(hole, solid, parameters_.inventory);
    }
    inventory_.capacity_quantum = capacity_quantum(width_, height_, thickness_);
    volumes_ = ApparentVolumes{};
    volumes_.reset(volume_update_mode(), domains, particles.position,
                   parameters_.parallel_min_items);
    set_solver_topology(particles.radius);
    balance_.start(inventory_);
    fluid_force_.assign(particles.size(), Vec2{});
    fluid_moment_.assign(particles.size(), 0.0);
    particle_forced_.assign(particles.size(), 0);
    forced_particles_.clear();
    forced_particles_.reserve(particles.size()); // no allocation as the forced set grows
    contact_list_revision_ = unknown_revision;
    flow_pending_steps_ = 0;
    flow_pending_time_ = 0.0;
    list_saturated_domains(); // the cavity: it may be compressed before the first flow step
    enabled_ = true;
}

void FluidCoupling::list_broken_bonds(const Bonds& bonds) {
    broken_bonds_.clear();
    for (std::size_t k = 0; k < bonds.size(); ++k)
        if (!bonds[k].intact)
            broken_bonds_.push_back(static_cast<std::int32_t>(k));
}

void FluidCoupling::note_broken_bonds(std::span<const std::int32_t> bonds) {
    broken_bonds_.insert(broken_bonds_.end(), bonds.begin(), bonds.end());
}

void FluidCoupling::saturate_all() {
    synchronise(); // every V_r of the last step, to fill to
    for (std::size_t d = 0; d < inventory_.size(); ++d)
        inventory_.fill_to_pressure(static_cast<int>(d), 0.0);
    volumes_.require_full_pass(); // every domain's state changed
    list_saturated_domains();     // all of them: pressurised by the next compression
    balance_.start(inventory_);
}

VolumeUpdate FluidCoupling::volume_update_mode() const {
    // The wet-region step asks for the domains it reads (VolumeSource); the full step
    // of the other schemes reads every domain.
    const bool wet_region =
        parameters_.solver.scheme == FluidScheme::implicit_euler &&
        parameters_.solver.linear_solver == FluidLinearSolver::conjugate_gradient;
    return wet_region ? parameters_.volume_update : VolumeUpdate::every_step;
}

void FluidCoupling::synchronise() const {
    if (enabled_)
        volumes_.synchronise(network_, inventory_, thickness_);
}

const FlowNetwork& FluidCoupling::network() const {
    synchronise();
    return network_;
}

const DomainInventory& FluidCoupling::inventory() const {
    synchronise();
    return inventory_;
}

bool FluidCoupling::collect_adjoining(const Particles& particles, Bonds& bonds, Contacts& contacts,
                                      bool unchanged_list) {
    // The flags record by record (in parallel: each record is its own), counting the
    // flips; then, if anything may have changed, the list in record order.
    const double limit = parameters_.separation_limit;
    const auto bond_count = static_cast<std::int64_t>(bonds.size());
    const auto contact_count = static_cast<std::int64_t>(contacts.size());
    const auto distance_squared = [&](std::int32_t i, std::int32_t j) {
        return norm_squared(particles.position[at(j)] - particles.position[at(i)]);
    };
    const std::int64_t threshold = parameters_.parallel_min_items;
    std::int64_t flips = 0;
    // With the same contact list, only broken bonds can change: an intact bond adjoins
    // (its flag has been true since start()) and bonds never heal.
    const auto broken_count = static_cast<std::int64_t>(broken_bonds_.size());
    const std::int64_t bonds_to_visit = unchanged_list ? broken_count : bond_count;
#pragma omp parallel if (bonds_to_visit + contact_count >= threshold) reduction(+ : flips)
    {
#pragma omp for schedule(static) nowait
        for (std::int64_t q = 0; q < bonds_to_visit; ++q) {
            const std::size_t k = unchanged_list ? at(broken_bonds_[static_cast<std::size_t>(q)])
                                                 : static_cast<std::size_t>(q);
            Bond& b = bonds[k];
            const bool now =
                b.intact || adjoins(false, b.adjoining, distance_squared(b.i, b.j),
                                    particles.radius[at(b.i)] + particles.radius[at(b.j)], limit);
            flips += now != b.adjoining ? 1 : 0;
            b.adjoining = now;
        }
#pragma omp for schedule(static)
        for (std::int64_t k = 0; k < contact_count; ++k) {
            Contact& c = contacts[static_cast<std::size_t>(k)];
            const bool now = adjoins(false, c.adjoining, distance_squared(c.i, c.j),
                                     particles.radius[at(c.i)] + particles.radius[at(c.j)], limit);
            flips += now != c.adjoining ? 1 : 0;
            c.adjoining = now;
        }
    }
    if (unchanged_list && flips == 0)
        return false; // the same records with the same flags: the same pairs
    list_adjoining_pairs(bonds, contacts);
    return pairs_ != network_pairs_;
}

void FluidCoupling::list_adjoining_pairs(const Bonds& bonds, const Contacts& contacts) {
    pairs_.clear();
    sources_.clear();
    for (std::size_t k = 0; k < bonds.size(); ++k)
        if (bonds[k].adjoining) {
            pairs_.emplace_back(bonds[k].i, bonds[k].j);
            sources_.push_back({static_cast<std::int32_t>(k), false});
        }
    for (std::size_t k = 0; k < contacts.size(); ++k)
        if (contacts[k].adjoining) {
            pairs_.emplace_back(contacts[k].i, contacts[k].j);
            sources_.push_back({static_cast<std::int32_t>(k), true});
        }
}

void FluidCoupling::rebuild_network(std::span<const Vec2> position,
                                    std::span<const double> radius) {
    network_.rebuild({position, radius, pairs_, borehole_ring_, width_, height_});
    network_pairs_ = pairs_;
    network_position_.assign(position.begin(), position.end());
}

void FluidCoupling::change_topology(const Particles& particles) {
    const std::span<const Vec2> position = particles.position;
    next_network_.rebuild({position, particles.radius, pairs_, borehole_ring_, width_, height_});
    transfer_.compute(network_, next_network_, position);

    const auto domains = static_cast<std::size_t>(next_network_.domain_count());
    DomainInventory next;
    next.fluid_volume.assign(domains, 0.0);
    next.solid_volume.assign(domains, 0.0);
    next.floor_volume.assign(domains, 0.0);
    next.apparent_volume.resize(domains);
    next.pressure.assign(domains, 0.0);
    next.kind.assign(domains, DomainKind::rock);
    next.hit_floor.assign(domains, 0);
    next.saturated_dry.assign(domains, 0);
    next.bulk_modulus = inventory_.bulk_modulus;
    next.counters = inventory_.counters;
    next.capacity_quantum = inventory_.capacity_quantum;
    next.porosity_capacity = inventory_.porosity_capacity;

    // V_f, V_s and the floor are additive and shared by area (spec section 8); the
    // fluid of a region that opened to the outside leaves through the side it met.
    std::array<double, 4> outflow{};
    transfer_.apply(inventory_.fluid_volume, next.fluid_volume, &outflow);
    transfer_.apply(inventory_.solid_volume, next.solid_volume);
    transfer_.apply(inventory_.floor_volume, next.floor_volume);
    for (WallSide side : all_wall_sides)
        if (outflow[static_cast<std::size_t>(side)] != 0.0)
            balance_.add_outflow(side, outflow[static_cast<std::size_t>(side)]);

    next_network_.update_areas(position);
    const InventoryParameters& rule = parameters_.inventory;
    for (std::size_t d = 0; d < domains; ++d) {
        const double v = next_network_.domains()[d].area * thickness_;
        if (!(v > 0.0))
            throw SimulationError(fmt::format(
                "fluid: domain {} of the new flow network has a non-positive area {:.6g} m^2 "
                "(particles overlap across a channel)",
                d, next_network_.domains()[d].area));
        next.apparent_volume[d] = v;
        if (transfer_.unsourced(static_cast<std::int32_t>(d))) {
            // Enclosed where no domain was: a dry rock domain (no fluid is created).
            next.solid_volume[d] = (1.0 - rule.porosity) * v;
            next.floor_volume[d] = rule.floor_fraction * rule.porosity * v;
            next.fluid_volume[d] = 0.0;
        }
    }
    const std::int32_t hole = next_network_.borehole_domain();
    if (!borehole_ring_.empty() && hole >= 0)
        next.kind[at(hole)] = DomainKind::cavity;
    for (std::size_t d = 0; d < domains; ++d)
        next.follow_capacity_rule(d);
    next.refresh_pressures();

    std::swap(network_, next_network_);
    inventory_ = std::move(next);
    network_pairs_ = pairs_;
    network_position_.assign(position.begin(), position.end());
    volumes_.reset(volume_update_mode(), domains, position, parameters_.parallel_min_items);
    set_solver_topology(particles.radius);
    ++statistics_.topology_changes;
}

void FluidCoupling::set_solver_topology(std::span<const double> radius) {
    const auto channels = network_.channels();
    node_a_.resize(channels.size());
    node_b_.resize(channels.size());
    closure_force_.resize(channels.size());
    conductance_factor_.resize(channels.size());
    boundary_channels_.clear();
    for (std::size_t k = 0; k < channels.size(); ++k) {
        // L_p = D (E2, E14), F0 = sigma_0 D t (E15), C = w^3 t / (12 mu L_p) (E14).
        const double length = channel_length(radius[at(channels[k].i)], radius[at(channels[k].j)]);
        closure_force_[k] = closure_force(length, thickness_, parameters_.channel.closure_stress);
        conductance_factor_[k] =
            channel_conductance(1.0, length, thickness_, parameters_.fluid.viscosity);
        std::int32_t a = channels[k].plus_side, b = channels[k].minus_side;
        if (!is_domain(a) && !is_domain(b)) {
            // The outside on both sides (a chain hanging off the specimen): it carries
            // nothing; a self-loop of domain 0 says so to the solver.
            a = 0;
            b = 0;
        }
        node_a_[k] = a;
        node_b_[k] = b;
        if (!is_domain(a) || !is_domain(b))
            boundary_channels_.push_back(static_cast<std::int32_t>(k));
    }
    const std::size_t m = channels.size();
    aperture_.resize(m);
    conductance_.resize(m);
    force_channels_.resize(m);
    domain_volume_scratch_.resize(inventory_.size());
    flow_domains_.reserve(inventory_.size()); // no allocation between topology changes
    if (network_.domain_count() > 0)
        solver_.set_topology({network_.domain_count(), node_a_, node_b_});
}

void FluidCoupling::evaluate_channel(std::size_t k, const Particles& particles, const Bonds& bonds,
                                     const Contacts& contacts) {
    const ChannelSource s = sources_[k];
    std::int32_t i = 0, j = 0;
    double force = 0.0, rest = 0.0;
    if (s.contact) {
        const Contact& c = contacts[at(s.index)];
        i = c.i;
        j = c.j;
        force = c.normal_force;
        rest = particles.radius[at(i)] + particles.radius[at(j)];
    } else {
        const Bond& b = bonds[at(s.index)];
        i = b.i;
        j = b.j;
        force = b.normal_force;
        // d0: L0 while bonded (E15/E16 about the bond's rest length); a broken
        // record is a contact, zero force at touch.
        rest = b.intact ? b.rest_distance : particles.radius[at(i)] + particles.radius[at(j)];
    }
    // E15 (F > 0) does not use the opening: the distance only where E16 applies.
    const double opening =
        force > 0.0 ? 0.0 : norm(particles.position[at(j)] - particles.position[at(i)]) - rest;
    // E15/E16 and E14 with the channel's F0 and t / (12 mu L_p) fixed at the topology
    // change (they depend on the radii only).
    const double w =
        channel_aperture(force, opening, parameters_.channel.zero_load_aperture, closure_force_[k]);
    aperture_[k] = w;
    conductance_[k] = w * w * w * conductance_factor_[k];
}

void FluidCoupling::evaluate_all_apertures(const Particles& particles, const Bonds& bonds,
                                           const Contacts& contacts) {
    const auto count = static_cast<std::int64_t>(sources_.size());
#pragma omp parallel for schedule(static) if (count >= parameters_.parallel_min_items)
    for (std::int64_t q = 0; q < count; ++q)
        evaluate_channel(static_cast<std::size_t>(q), particles, bonds, contacts);
}

// What the pressure solver asks for: the conductances of the channels it needs.
class FluidCoupling::ApertureSource final : public ChannelConductanceSource {
  public:
    ApertureSource(FluidCoupling& fluid, const Particles& particles, const Bonds& bonds,
                   const Contacts& contacts)
        : fluid_(fluid), particles_(particles), bonds_(bonds), contacts_(contacts) {}
    void evaluate(std::span<const std::int32_t> channels) override {
        for (const std::int32_t k : channels)
            fluid_.evaluate_channel(static_cast<std::size_t>(k), particles_, bonds_, contacts_);
    }
    void evaluate_all() override { fluid_.evaluate_all_apertures(particles_, bonds_, contacts_); }

  private:
    FluidCoupling& fluid_;
    const Particles& particles_;
    const Bonds& bonds_;
    const Contacts& contacts_;
};

// What the pressure solver asks for: the inventory entries of the domains it reaches.
class FluidCoupling::VolumeSource final : public DomainInventorySource {
  public:
    explicit VolumeSource(FluidCoupling& fluid) : fluid_(fluid) {}
    void prepare(int domain) override {
        fluid_.volumes_.prepare(domain, fluid_.network_, fluid_.inventory_, fluid_.thickness_);
    }
    void prepare_all() override {
        fluid_.volumes_.prepare_all(fluid_.network_, fluid_.inventory_, fluid_.thickness_);
    }

  private:
    FluidCoupling& fluid_;
};

double FluidCoupling::side_pressure(std::int32_t side) const {
    if (is_domain(side))
        return inventory_.pressure[at(side)];
    const FluidBoundary& b = parameters_.boundaries[static_cast<std::size_t>(boundary_side(side))];
    return b.kind == FluidBoundaryKind::fixed_pressure ? b.pressure : 0.0;
}

// E19 and E20 channel by channel. For a channel (i, j), n = (x_j - x_i)/d, s = z x n,
// the corner formula of E19 summed over a particle's corners regroups exactly by
// channel: the half-edge i -> j is e_a of the corner of the domain on its left (+s)
// and e_b of the corner of the domain on its right, so channel k adds
// P+ r_i t R(n) - P- r_i t R(n) = -(P+ - P-) r_i t s to particle i, and the same with
// r_j to particle j (R(x, y) = (y, -x) = -s for n). The outside pushes on nothing, so
// a side reservoir counts 0 there. E20 adds -(w/2)(P+ - P-) t s to both, with the
// reservoir's pressure and no drag at a sealed side, and the moments -r_i f, +r_j f.
// The tests check the regrouping against E19 summed over the corners.
void FluidCoupling::compute_forces(const Particles& particles, const Bonds& bonds,
                                   const Contacts& contacts, bool after_flow) {
    const double t = thickness_;
    const auto channels = network_.channels();
    channel_push_.resize(channels.size());
    const auto domain_pressure = [&](std::int32_t side) {
        return is_domain(side) ? inventory_.pressure[at(side)] : 0.0;
    };
    // The channels that can push: after a wet-region step, those of the touched domains
    // with a pressure and those of a side reservoir at a pressure (every other channel
    // has zero pressure on both sides), in increasing order, so that each particle sums
    // its channels in the order of the full loop. Between flow steps the same from the
    // domains that may be pressurised (a superset of the saturated ones, so the set is
    // the same whichever superset: a resumed run pushes as an uninterrupted one).
    force_channels_.clear();
    const bool listed = wet_region_step_ || !after_flow;
    const std::size_t all = listed ? 0 : channels.size();
    if (listed) {
        const std::span<const int> domains =
            after_flow ? solver_.touched_domains() : std::span<const int>(flow_domains_);
        for (const int d : domains)
            if (inventory_.pressure[at(d)] != 0.0)
                for (const std::int32_t k : solver_.domain_channels(d))
                    force_channels_.insert(at(k));
        for (const std::int32_t k : boundary_channels_) {
            const FlowChannel& c = channels[at(k)];
            if (side_pressure(c.plus_side) != 0.0 || side_pressure(c.minus_side) != 0.0)
                force_channels_.insert(at(k));
        }
    }
    // Between flow steps E20's aperture is this step's (E15/E16), as a flow step has it.
    if (!after_flow)
        force_channels_.for_each(
            [&](std::size_t k) { evaluate_channel(k, particles, bonds, contacts); });
    const auto push_of = [&](std::size_t k) {
        const FlowChannel& c = channels[k];
        ChannelPush& push = channel_push_[k];
        push = {};
        if (c.plus_side == c.minus_side)
            return; // the same face on both sides: no net pressure, no flow
        push.arc = (domain_pressure(c.plus_side) - domain_pressure(c.minus_side)) * t;
        if (!sealed_side(c.plus_side) && !sealed_side(c.minus_side))
            push.drag =
                0.5 * aperture_[k] * (side_pressure(c.plus_side) - side_pressure(c.minus_side)) * t;
        if (push.arc == 0.0 && push.drag == 0.0)
            return;
        const Vec2 delta = particles.position[at(c.j)] - particles.position[at(c.i)];
        push.s = perp(delta / norm(delta));
    };
    if (listed) {
        force_channels_.for_each(push_of);
    } else {
        const auto m = static_cast<std::int64_t>(all);
#pragma omp parallel for schedule(static) if (m >= parameters_.parallel_min_items)
        for (std::int64_t q = 0; q < m; ++q)
            push_of(static_cast<std::size_t>(q));
    }
    for (const std::int32_t p : forced_particles_) {
        fluid_force_[at(p)] = Vec2{};
        fluid_moment_[at(p)] = 0.0;
        particle_forced_[at(p)] = 0;
    }
    forced_particles_.clear();
    const auto force_on = [&](std::int32_t p) -> std::size_t {
        if (particle_forced_[at(p)] == 0) {
            particle_forced_[at(p)] = 1;
            forced_particles_.push_back(p);
        }
        return at(p);
    };
    const auto scatter = [&](std::size_t k) {
        const ChannelPush& push = channel_push_[k];
        if (push.arc == 0.0 && push.drag == 0.0)
            return;
        const FlowChannel& c = channels[k];
        const double ri = particles.radius[at(c.i)], rj = particles.radius[at(c.j)];
        const std::size_t i = force_on(c.i), j = force_on(c.j);
        fluid_force_[i] -= (ri * push.arc + push.drag) * push.s;
        fluid_force_[j] -= (rj * push.arc + push.drag) * push.s;
        fluid_moment_[i] -= ri * push.drag;
        fluid_moment_[j] += rj * push.drag;
    };
    // Channel by channel in increasing order: each particle sums in the full loop's order.
    if (listed)
        force_channels_.for_each(scatter);
    else
        for (std::size_t k = 0; k < all; ++k)
            scatter(k);
}

bool FluidCoupling::sealed_side(std::int32_t side) const {
    return !is_domain(side) &&
           parameters_.boundaries[static_cast<std::size_t>(boundary_side(side))].kind ==
               FluidBoundaryKind::no_flow;
}

void FluidCoupling::step(const Particles& particles, Bonds& bonds, Contacts& contacts, double dt,
                         std::int64_t contact_list_revision) {
    if (!enabled_)
        return;
    FluidStageTimes& times = statistics_.times;
    auto clock = std::chrono::steady_clock::now();
    const auto lap = [&clock](double& into) {
        const auto now = std::chrono::steady_clock::now();
        into += std::chrono::duration<double>(now - clock).count();
        clock = now;
    };
    const bool same_list = contact_list_revision != unknown_revision &&
                           contact_list_revision == contact_list_revision_;
    const bool changed = collect_adjoining(particles, bonds, contacts, same_list);
    contact_list_revision_ = contact_list_revision;
    lap(times.adjacency);
    if (changed) {
        // The old network's domains at the last step's positions first: its capacity
        // changes up to then are counted, as the every-step update counts them.
        synchronise();
        change_topology(particles);
        lap(times.topology);
    }
    // The storage law every step (E17/E18 through the inventory): each domain's pressure
    // follows its pore volume at this step's positions, whether or not the flow runs.
    const std::int64_t saturations = inventory_.counters.saturated_without_inflow;
    volumes_.update(network_, inventory_, particles.position, thickness_);
    lap(times.volumes);
    // Multi-rate flow: the flow runs once its interval is over, over the interval's
    // summed length (backward Euler is stable for any step), or earlier when the
    // pressurised set may have left the last flow step's region: a new network, or a
    // domain the storage law saturated (docs/fluid-coupling.md, "Multi-rate flow").
    flow_pending_time_ += dt;
    ++flow_pending_steps_;
    const bool interval_over = flow_pending_steps_ >= parameters_.flow_interval_steps;
    const bool flow =
        interval_over || changed || inventory_.counters.saturated_without_inflow != saturations;
    if (flow) {
        const double flow_dt = flow_pending_time_;
        flow_pending_time_ = 0.0;
        flow_pending_steps_ = 0;
        ++statistics_.flow_steps;
        if (!interval_over)
            ++statistics_.early_flow_steps;
        // The apertures: all of them for the explicit scheme, else those the solver asks
        // for (timed with the solve).
        ApertureSource apertures(*this, particles, bonds, contacts);
        VolumeSource volumes(*this);
        wet_region_step_ =
            parameters_.solver.scheme == FluidScheme::implicit_euler &&
            parameters_.solver.linear_solver == FluidLinearSolver::conjugate_gradient;
        if (!wet_region_step_)
            evaluate_all_apertures(particles, bonds, contacts);
        lap(times.apertures);
        const Injection injection{injection_rate_ != 0.0 ? network_.borehole_domain() : -1,
                                  injection_rate_};
        side_inflow_rate_ = {};
        if (network_.domain_count() > 0) {
            statistics_.last_step =
                wet_region_step_ ? solver_.step_wet_region(inventory_, conductance_, apertures,
                                                           parameters_.boundaries, injection,
                                                           flow_dt, balance_, &volumes)
                                 : solver_.step(inventory_, conductance_, parameters_.boundaries,
                                                injection, flow_dt, balance_);
            // A CG stall inside the wet-region step falls back to the full step, which
            // leaves no region: the forces then look at every channel.
            wet_region_step_ = wet_region_step_ && solver_.last_step_was_wet_region();
            const auto volumes = solver_.channel_volumes();
            for (const std::int32_t channel : boundary_channels_) {
                const auto k = static_cast<std::size_t>(channel);
                // q from node_a to node_b: into the specimen when it leaves a reservoir.
                if (!is_domain(node_a_[k]))
                    side_inflow_rate_[static_cast<std::size_t>(boundary_side(node_a_[k]))] +=
                        volumes[k] / flow_dt;
                else if (!is_domain(node_b_[k]))
                    side_inflow_rate_[static_cast<std::size_t>(boundary_side(node_b_[k]))] -=
                        volumes[k] / flow_dt;
            }
            const double bound = statistics_.last_step.explicit_stable_dt;
            if (std::isfinite(bound) && bound > 0.0)
                statistics_.max_explicit_stable_dt_ratio =
                    std::max(statistics_.max_explicit_stable_dt_ratio, flow_dt / bound);
        }
        last_dt_ = flow_dt;
        if (parameters_.flow_interval_steps > 1) {
            // Until the next flow step only the domains of this one's region can be
            // pressurised (a domain outside it gets no flow and is unsaturated).
            if (wet_region_step_) {
                const auto touched = solver_.touched_domains();
                flow_domains_.assign(touched.begin(), touched.end());
            } else {
                list_saturated_domains();
            }
        }
        lap(times.solve);
    }
    compute_forces(particles, bonds, contacts, flow);
    lap(times.forces);
    statistics_.volumes = volumes_.statistics();
    time_ += dt;
    ++statistics_.steps;
}

void FluidCoupling::list_saturated_domains() {
    flow_domains_.clear();
    for (std::size_t d = 0; d < inventory_.size(); ++d)
        if (inventory_.saturated(d))
            flow_domains_.push_back(static_cast<int>(d));
}

double FluidCoupling::channel_flow_rate(std::size_t channel) const {
    const auto volumes = solver_.channel_volumes();
    if (last_dt_ <= 0.0 || channel >= volumes.size())
        return 0.0;
    return volumes[channel] / last_dt_;
}

FluidBalanceReport FluidCoupling::balance_report() const {
    return evaluate_fluid_balance(balance_, inventory_);
}

double FluidCoupling::borehole_pressure() const {
    const std::int32_t d = network_.borehole_domain();
    return d >= 0 ? inventory_.pressure[at(d)] : 0.0;
}

FluidState FluidCoupling::state() const {
    synchronise(); // every V_r of the last step
    FluidState s;
    s.enabled = enabled_;
    s.network_pairs = network_pairs_;
    s.network_position = network_position_;
    s.borehole_ring = borehole_ring_;
    s.width = width_;
    s.height = height_;
    s.inventory = inventory_;
    s.balance = balance_;
    s.injection_rate = injection_rate_;
    s.time = time_;
    s.topology_changes = statistics_.topology_changes;
    s.steps = statistics_.steps;
    s.forced_particles = forced_particles_;
    for (const std::int32_t p : forced_particles_) {
        s.forced_force.push_back(fluid_force_[at(p)]);
        s.forced_moment.push_back(fluid_moment_[at(p)]);
    }
    s.flow_pending_steps = flow_pending_steps_;
    s.flow_pending_time = flow_pending_time_;
    s.side_inflow_rate = side_inflow_rate_;
    return s;
}

void FluidCoupling::restore(const FluidParameters& parameters, const FluidState& state,
                            const Particles& particles, const Bonds& bonds,
                            const Contacts& contacts, double thickness) {
    enabled_ = state.enabled;
    if (!enabled_)
        return;
    check_flow_interval(parameters);
    list_broken_bonds(bonds);
    parameters_ = parameters;
    solver_ = PressureSolver(parameters.solver);
    width_ = state.width;
    height_ = state.height;
    thickness_ = thickness;
    borehole_ring_ = state.borehole_ring;
    pairs_ = state.network_pairs;
    rebuild_network(state.network_position, particles.radius);
    // The channels' records as the last adjacency pass listed them (from the adjoining
    // flags), so that the apertures can be evaluated before the next step.
    list_adjoining_pairs(bonds, contacts);
    pairs_ = state.network_pairs;
    if (static_cast<std::size_t>(network_.domain_count()) != state.inventory.size())
        throw std::invalid_argument(
            fmt::format("fluid state: {} domains in the inventory, the network has {}",
                        state.inventory.size(), network_.domain_count()));
    inventory_ = state.inventory;
    inventory_.capacity_quantum = capacity_quantum(width_, height_, thickness_);
    inventory_.porosity_capacity = porosity_capacity(parameters_.inventory);
    // The saved entries are those of the last step before the checkpoint (state()
    // brought them all up to date); the next step updates every domain.
    volumes_ = ApparentVolumes{};
    volumes_.reset(volume_update_mode(), inventory_.size(), particles.position,
                   parameters_.parallel_min_items);
    balance_ = state.balance;
    injection_rate_ = state.injection_rate;
    time_ = state.time;
    statistics_ = {};
    statistics_.topology_changes = state.topology_changes;
    statistics_.steps = state.steps;
    set_solver_topology(particles.radius);
    fluid_force_.assign(particles.size(), Vec2{});
    fluid_moment_.assign(particles.size(), 0.0);
    particle_forced_.assign(particles.size(), 0);
    forced_particles_ = state.forced_particles;
    forced_particles_.reserve(particles.size()); // a copy holds only the saved ones
    for (std::size_t k = 0; k < forced_particles_.size(); ++k) {
        const std::size_t p = at(forced_particles_[k]);
        fluid_force_[p] = state.forced_force[k];
        fluid_moment_[p] = state.forced_moment[k];
        particle_forced_[p] = 1;
    }
    contact_list_revision_ = unknown_revision;
    // Mid-interval: the phase as saved; the domains that may be pressurised until the
    // next flow step, as every saturated one (the forces come out the same as from the
    // last flow step's region, compute_forces).
    flow_pending_steps_ = state.flow_pending_steps;
    flow_pending_time_ = state.flow_pending_time;
    side_inflow_rate_ = state.side_inflow_rate;
    list_saturated_domains();
}

} // namespace hfdem
