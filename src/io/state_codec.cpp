#include "io/state_codec.hpp"

#include <fmt/format.h>
#include <type_traits>
#include <utility>
#include <vector>

namespace hfdem {

// The codec below writes each record field by field. A new field in one of these
// records must be added to it (and the format version raised): these field counts
// catch a record that grew without the codec (even by a bool that fits in padding,
// which sizeof misses), the sizes one whose field changed type.
static_assert(aggregate_field_count<Vec2>() == 2 && sizeof(Vec2) == 16,
              "Vec2 changed: update the checkpoint codec and version");
static_assert(aggregate_field_count<Particles>() == 9,
              "Particles changed: update the checkpoint codec and version");
static_assert(aggregate_field_count<Wall>() == 8 && sizeof(Wall) == 56,
              "Wall changed: update the checkpoint codec and version");
static_assert(aggregate_field_count<Walls>() == 1,
              "Walls changed: update the checkpoint codec and version");
static_assert(aggregate_field_count<SpringState>() == 6 && sizeof(SpringState) == 48,
              "SpringState changed: update the checkpoint codec and version");
// Bond, Contact and WallContact count their SpringState base as one field.
static_assert(aggregate_field_count<Bond>() == 9 && sizeof(Bond) == 96,
              "Bond changed: update the checkpoint codec and version");
static_assert(aggregate_field_count<Contact>() == 5 && sizeof(Contact) == 72,
              "Contact changed: update the checkpoint codec and version");
static_assert(aggregate_field_count<WallContact>() == 3 && sizeof(WallContact) == 56,
              "WallContact changed: update the checkpoint codec and version");
static_assert(aggregate_field_count<Crack>() == 14 && sizeof(Crack) == 104,
              "Crack changed: update the checkpoint codec and version");
static_assert(aggregate_field_count<PairForce>() == 3 && sizeof(PairForce) == 32,
              "PairForce changed: update the checkpoint codec and version");
static_assert(aggregate_field_count<SimulationState>() == 18,
              "SimulationState changed: update the checkpoint codec and version");
static_assert(aggregate_field_count<FluidState>() == 18,
              "FluidState changed: update the checkpoint codec and version");
// DomainInventory's 11th to 13th fields are not saved: block_counters is scratch, and
// capacity_quantum and porosity_capacity are set by the owner (FluidCoupling::restore).
static_assert(aggregate_field_count<DomainInventory>() == 13,
              "DomainInventory changed: update the checkpoint codec and version");
static_assert(aggregate_field_count<InventoryCounters>() == 5 && sizeof(InventoryCounters) == 40,
              "InventoryCounters changed: update the checkpoint codec and version");
static_assert(aggregate_field_count<FluidBalance>() == 3 && sizeof(FluidBalance) == 88,
              "FluidBalance changed: update the checkpoint codec and version");
static_assert(aggregate_field_count<CompensatedSum>() == 2 && sizeof(CompensatedSum) == 16,
              "CompensatedSum changed: update the checkpoint codec and version");
static_assert(std::is_same_v<ParticlePair, std::pair<std::int32_t, std::int32_t>>,
              "ParticlePair changed: update the checkpoint codec and version");
static_assert(
    std::is_same_v<std::underlying_type_t<DomainKind>, std::uint8_t> &&
        std::is_same_v<decltype(DomainInventory::hit_floor), std::vector<std::uint8_t>> &&
        std::is_same_v<decltype(DomainInventory::saturated_dry), std::vector<std::uint8_t>>,
    "DomainInventory changed: update the checkpoint codec and version");

namespace {

// ---------------------------------------------------------------------------------
// The records
// ---------------------------------------------------------------------------------

void put(BinaryWriter& w, const PairForce& f) {
    w.vec2(f.force_on_j);
    w.f64(f.moment_i);
    w.f64(f.moment_j);
}
PairForce get_pair_force(BinaryReader& r) {
    PairForce f;
    f.force_on_j = r.vec2();
    f.moment_i = r.f64();
    f.moment_j = r.f64();
    return f;
}

void put(BinaryWriter& w, const Particles& p) {
    w.count(p.size());
    for (const auto* field : {&p.position, &p.velocity, &p.force})
        for (Vec2 v : *field)
            w.vec2(v);
    for (const auto* field : {&p.radius, &p.mass, &p.inertia, &p.rotation, &p.spin, &p.moment})
        for (double v : *field)
            w.f64(v);
}
Particles get_particles(BinaryReader& r) {
    Particles p;
    // Nine fields, 3 x 16 + 6 x 8 bytes per particle.
    const std::size_t n = r.count(3 * 16 + 6 * 8, "particle count");
    for (auto* field : {&p.position, &p.velocity, &p.force}) {
        field->resize(n);
        for (Vec2& v : *field)
            v = r.vec2();
    }
    for (auto* field : {&p.radius, &p.mass, &p.inertia, &p.rotation, &p.spin, &p.moment}) {
        field->resize(n);
        for (double& v : *field)
            v = r.f64();
    }
    return p;
}

void put(BinaryWriter& w, const Walls& walls) {
    for (const Wall& wall : walls.wall) {
        w.boolean(wall.active);
        w.u8(static_cast<std::uint8_t>(wall.control));
        w.f64(wall.position);
        w.f64(wall.inward_velocity);
        w.f64(wall.target_stress);
        w.f64(wall.normal_force);
        w.f64(wall.shear_force);
        w.f64(wall.length);
    }
}
Walls get_walls(BinaryReader& r) {
    Walls walls;
    for (Wall& wall : walls.wall) {
        wall.active = r.boolean();
        wall.control = r.enumeration<WallControl>(3, "wall control");
        wall.position = r.f64();
        wall.inward_velocity = r.f64();
        wall.target_stress = r.f64();
        wall.normal_force = r.f64();
        wall.shear_force = r.f64();
        wall.length = r.f64();
    }
    return walls;
}

// The springs every interaction carries, one codec for the three records below.
void put_springs(BinaryWriter& w, const SpringState& s) {
    for (double v : {s.normal_stiffness, s.shear_stiffness, s.normal_damping, s.shear_damping,
                     s.shear_force, s.normal_force})
        w.f64(v);
}
void get_springs(BinaryReader& r, SpringState& s) {
    for (double* v : {&s.normal_stiffness, &s.shear_stiffness, &s.normal_damping, &s.shear_damping,
                      &s.shear_force, &s.normal_force})
        *v = r.f64();
}

void put(BinaryWriter& w, const Bond& b) {
    w.i32(b.i);
    w.i32(b.j);
    put_springs(w, b);
    for (double v : {b.rotational_stiffness, b.rest_distance, b.width, b.moment})
        w.f64(v);
    w.boolean(b.intact);
    w.boolean(b.adjoining);
}
Bond get_bond(BinaryReader& r) {
    Bond b;
    b.i = r.i32();
    b.j = r.i32();
    get_springs(r, b);
    for (double* v : {&b.rotational_stiffness, &b.rest_distance, &b.width, &b.moment})
        *v = r.f64();
    b.intact = r.boolean();
    b.adjoining = r.boolean();
    return b;
}

void put(BinaryWriter& w, const Contact& c) {
    w.i32(c.i);
    w.i32(c.j);
    put_springs(w, c);
    w.f64(c.width);
    w.boolean(c.adjoining);
}
Contact get_contact(BinaryReader& r) {
    Contact c;
    c.i = r.i32();
    c.j = r.i32();
    get_springs(r, c);
    c.width = r.f64();
    c.adjoining = r.boolean();
    return c;
}

void put(BinaryWriter& w, const WallContact& c) {
    w.i32(c.particle);
    w.u8(static_cast<std::uint8_t>(c.side));
    put_springs(w, c);
}
WallContact get_wall_contact(BinaryReader& r) {
    WallContact c;
    c.particle = r.i32();
    c.side = r.enumeration<WallSide>(4, "wall side");
    get_springs(r, c);
    return c;
}

void put(BinaryWriter& w, const Crack& c) {
    w.i64(c.step);
    w.f64(c.time);
    w.vec2(c.position);
    w.f64(c.orientation);
    w.f64(c.length);
    w.u8(static_cast<std::uint8_t>(c.mode));
    w.u8(static_cast<std::uint8_t>(c.criterion));
    w.f64(c.normal_stress);
    w.f64(c.shear_stress);
    w.f64(c.energy);
    w.i32(c.particle_i);
    w.i32(c.particle_j);
    w.i32(c.bond);
    w.f64(c.borehole_pressure);
}
Crack get_crack(BinaryReader& r) {
    Crack c;
    c.step = r.i64();
    c.time = r.f64();
    c.position = r.vec2();
    c.orientation = r.f64();
    c.length = r.f64();
    c.mode = r.enumeration<CrackMode>(2, "crack mode");
    c.criterion = r.enumeration<FailureCriterion>(2, "failure criterion");
    c.normal_stress = r.f64();
    c.shear_stress = r.f64();
    c.energy = r.f64();
    c.particle_i = r.i32();
    c.particle_j = r.i32();
    c.bond = r.i32();
    c.borehole_pressure = r.f64();
    return c;
}

void put(BinaryWriter& w, const CompensatedSum& s) {
    w.f64(s.sum);
    w.f64(s.compensation);
}
CompensatedSum get_compensated_sum(BinaryReader& r) {
    CompensatedSum s;
    s.sum = r.f64();
    s.compensation = r.f64();
    return s;
}

// The domain arrays each carry their own count (checked equal by check_fluid).
void put(BinaryWriter& w, const DomainInventory& inv) {
    for (const auto* field : {&inv.fluid_volume, &inv.solid_volume, &inv.apparent_volume,
                              &inv.floor_volume, &inv.pressure})
        w.list(*field, [&](double v) { w.f64(v); });
    w.list(inv.kind, [&](DomainKind k) { w.u8(static_cast<std::uint8_t>(k)); });
    for (const auto* flags : {&inv.hit_floor, &inv.saturated_dry})
        w.list(*flags, [&](std::uint8_t f) { w.u8(f); });
    w.f64(inv.bulk_modulus);
    w.i64(inv.counters.floor_hits);
    w.i64(inv.counters.floor_domains);
    w.i64(inv.counters.saturated_without_inflow);
    w.f64(inv.counters.capacity_change);
    w.f64(inv.counters.floor_capacity);
}
DomainInventory get_inventory(BinaryReader& r) {
    DomainInventory inv;
    for (auto* field : {&inv.fluid_volume, &inv.solid_volume, &inv.apparent_volume,
                        &inv.floor_volume, &inv.pressure})
        r.list(*field, 8, "fluid domain count", [&] { return r.f64(); });
    r.list(inv.kind, 1, "fluid domain count",
           [&] { return r.enumeration<DomainKind>(2, "fluid domain kind"); });
    // 0 or 1 (DomainInventory: "1 once ..."): read as flags, so anything else is refused.
    for (auto* flags : {&inv.hit_floor, &inv.saturated_dry})
        r.list(*flags, 1, "fluid domain count",
               [&] { return static_cast<std::uint8_t>(r.boolean() ? 1 : 0); });
    inv.bulk_modulus = r.f64();
    inv.counters.floor_hits = r.i64();
    inv.counters.floor_domains = r.i64();
    inv.counters.saturated_without_inflow = r.i64();
    inv.counters.capacity_change = r.f64();
    inv.counters.floor_capacity = r.f64();
    return inv;
}

void put(BinaryWriter& w, const FluidBalance& b) {
    put(w, b.injected);
    for (const CompensatedSum& side : b.outflow)
        put(w, side);
    w.f64(b.stored_at_start);
}
FluidBalance get_balance(BinaryReader& r) {
    FluidBalance b;
    b.injected = get_compensated_sum(r);
    for (CompensatedSum& side : b.outflow)
        side = get_compensated_sum(r);
    b.stored_at_start = r.f64();
    return b;
}

void put(BinaryWriter& w, const FluidState& f) {
    w.boolean(f.enabled);
    w.list(f.network_pairs, [&](const ParticlePair& pair) {
        w.i32(pair.first);
        w.i32(pair.second);
    });
    w.list(f.network_position, [&](Vec2 v) { w.vec2(v); });
    w.list(f.borehole_ring, [&](std::int32_t id) { w.i32(id); });
    w.f64(f.width);
    w.f64(f.height);
    put(w, f.inventory);
    put(w, f.balance);
    w.f64(f.injection_rate);
    w.f64(f.time);
    w.i64(f.topology_changes);
    w.i64(f.steps);
    w.list(f.forced_particles, [&](std::int32_t id) { w.i32(id); });
    w.list(f.forced_force, [&](Vec2 v) { w.vec2(v); });
    w.list(f.forced_moment, [&](double v) { w.f64(v); });
    w.i64(f.flow_pending_steps);
    w.f64(f.flow_pending_time);
    for (const double rate : f.side_inflow_rate)
        w.f64(rate);
}
FluidState get_fluid_state(BinaryReader& r) {
    FluidState f;
    f.enabled = r.boolean();
    r.list(f.network_pairs, 8, "fluid network pair count", [&] {
        const std::int32_t i = r.i32();
        return ParticlePair{i, r.i32()};
    });
    r.list(f.network_position, 16, "fluid network position count", [&] { return r.vec2(); });
    r.list(f.borehole_ring, 4, "borehole ring size", [&] { return r.i32(); });
    f.width = r.f64();
    f.height = r.f64();
    f.inventory = get_inventory(r);
    f.balance = get_balance(r);
    f.injection_rate = r.f64();
    f.time = r.f64();
    f.topology_changes = r.i64();
    f.steps = r.i64();
    r.list(f.forced_particles, 4, "forced-particle count", [&] { return r.i32(); });
    r.list(f.forced_force, 16, "forced-particle force count", [&] { return r.vec2(); });
    r.list(f.forced_moment, 8, "forced-particle moment count", [&] { return r.f64(); });
    f.flow_pending_steps = r.i64();
    f.flow_pending_time = r.f64();
    for (double& rate : f.side_inflow_rate)
        rate = r.f64();
    return f;
}

// What the codec cannot see as malformed but the fluid stage relies on: parallel
// domain arrays, and particle ids that exist (the network is rebuilt from them).
void check_fluid(const FluidState& f, std::size_t particles) {
    const DomainInventory& inv = f.inventory;
    const std::size_t domains = inv.fluid_volume.size();
    for (const std::size_t size :
         {inv.solid_volume.size(), inv.apparent_volume.size(), inv.floor_volume.size(),
          inv.pressure.size(), inv.kind.size(), inv.hit_floor.size(), inv.saturated_dry.size()})
        if (size != domains)
            throw MalformedData{fmt::format("the fluid inventory's arrays differ in length ({} "
                                            "fluid volumes, but an array of {})",
                                            domains, size)};
    if (!f.enabled)
        return;
    if (f.network_position.size() != particles)
        throw MalformedData{
            fmt::format("the fluid network was built at {} positions, but there are "
                        "{} particles",
                        f.network_position.size(), particles)};
    const auto check_id = [&](std::int32_t id, const char* what, std::size_t k) {
        if (id < 0 || static_cast<std::size_t>(id) >= particles)
            throw MalformedData{
                fmt::format("{} {} names particle {} of {}", what, k, id, particles)};
    };
    for (std::size_t k = 0; k < f.network_pairs.size(); ++k) {
        check_id(f.network_pairs[k].first, "fluid network pair", k);
        check_id(f.network_pairs[k].second, "fluid network pair", k);
    }
    for (std::size_t k = 0; k < f.borehole_ring.size(); ++k)
        check_id(f.borehole_ring[k], "borehole ring entry", k);
    if (f.forced_force.size() != f.forced_particles.size() ||
        f.forced_moment.size() != f.forced_particles.size())
        throw MalformedData{fmt::format("{} forced particles, but {} fluid forces and {} moments",
                                        f.forced_particles.size(), f.forced_force.size(),
                                        f.forced_moment.size())};
    for (std::size_t k = 0; k < f.forced_particles.size(); ++k)
        check_id(f.forced_particles[k], "forced particle", k);
}

void put_state(BinaryWriter& w, const SimulationState& s) {
    w.f64(s.time_step);
    w.f64(s.stable_time_step_estimate);
    w.f64(s.time);
    w.i64(s.step);
    w.i64(s.neighbour_rebuilds);
    w.boolean(s.neighbours_stale);
    put(w, s.particles);
    put(w, s.walls);
    w.list(s.bonds, [&](const Bond& b) { put(w, b); });
    w.list(s.contacts, [&](const Contact& c) { put(w, c); });
    w.list(s.wall_contacts, [&](const WallContact& c) { put(w, c); });
    w.list(s.cracks, [&](const Crack& c) { put(w, c); });
    for (const auto* forces : {&s.bond_forces, &s.contact_forces, &s.wall_contact_forces})
        w.list(*forces, [&](const PairForce& f) { put(w, f); });
    w.list(s.position_at_rebuild, [&](Vec2 v) { w.vec2(v); });
    w.list(s.wall_position_at_rebuild, [&](double v) { w.f64(v); });
    put(w, s.fluid);
}
SimulationState get_state(BinaryReader& r) {
    SimulationState s;
    s.time_step = r.f64();
    s.stable_time_step_estimate = r.f64();
    s.time = r.f64();
    s.step = r.i64();
    s.neighbour_rebuilds = r.i64();
    s.neighbours_stale = r.boolean();
    s.particles = get_particles(r);
    s.walls = get_walls(r);
    r.list(s.bonds, 90, "bond count", [&] { return get_bond(r); });
    r.list(s.contacts, 65, "contact count", [&] { return get_contact(r); });
    r.list(s.wall_contacts, 53, "wall-contact count", [&] { return get_wall_contact(r); });
    r.list(s.cracks, 102, "crack count", [&] { return get_crack(r); });
    for (auto* forces : {&s.bond_forces, &s.contact_forces, &s.wall_contact_forces})
        r.list(*forces, 32, "interaction-force count", [&] { return get_pair_force(r); });
    r.list(s.position_at_rebuild, 16, "rebuild-position count", [&] { return r.vec2(); });
    r.list(s.wall_position_at_rebuild, 8, "rebuild wall-position count", [&] { return r.f64(); });
    s.fluid = get_fluid_state(r);
    return s;
}

} // namespace

void put_simulation_state(BinaryWriter& w, const SimulationState& state) {
    put_state(w, state);
}

SimulationState get_simulation_state(BinaryReader& r) {
    SimulationState state = get_state(r);
    check_fluid(state.fluid, state.particles.size());
    return state;
}

} // namespace hfdem
