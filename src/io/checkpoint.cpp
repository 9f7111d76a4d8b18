#include "io/checkpoint.hpp"

#include "io/atomic_file.hpp"
#include "io/case_schema.hpp"

#include <bit>
#include <fmt/format.h>
#include <fstream>
#include <iterator>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

namespace hfdem {

namespace {

// The number of fields of an aggregate: the most initialisers T{...} accepts.
struct AnyField {
    template <class T> operator T() const; // never called: only for overload resolution
};
template <class T, std::size_t... I> constexpr bool brace_initialisable(std::index_sequence<I...>) {
    return requires {
        T{(void(I), AnyField{})...};
    };
}
template <class T, std::size_t N = 0> constexpr std::size_t field_count() {
    static_assert(std::is_aggregate_v<T>);
    if constexpr (brace_initialisable<T>(std::make_index_sequence<N + 1>{}))
        return field_count<T, N + 1>();
    else
        return N;
}

} // namespace

// The codec below writes each record field by field. A new field in one of these
// records must be added to it (and the format version raised): these field counts
// catch a record that grew without the codec (even by a bool that fits in padding,
// which sizeof misses), the sizes one whose field changed type.
static_assert(field_count<Vec2>() == 2 && sizeof(Vec2) == 16,
              "Vec2 changed: update the checkpoint codec and version");
static_assert(field_count<Particles>() == 9,
              "Particles changed: update the checkpoint codec and version");
static_assert(field_count<Wall>() == 8 && sizeof(Wall) == 56,
              "Wall changed: update the checkpoint codec and version");
static_assert(field_count<Walls>() == 1, "Walls changed: update the checkpoint codec and version");
static_assert(field_count<Bond>() == 14 && sizeof(Bond) == 96,
              "Bond changed: update the checkpoint codec and version");
static_assert(field_count<Contact>() == 10 && sizeof(Contact) == 72,
              "Contact changed: update the checkpoint codec and version");
static_assert(field_count<WallContact>() == 8 && sizeof(WallContact) == 56,
              "WallContact changed: update the checkpoint codec and version");
static_assert(field_count<Crack>() == 14 && sizeof(Crack) == 104,
              "Crack changed: update the checkpoint codec and version");
static_assert(field_count<PairForce>() == 3 && sizeof(PairForce) == 32,
              "PairForce changed: update the checkpoint codec and version");
static_assert(field_count<SimulationState>() == 18,
              "SimulationState changed: update the checkpoint codec and version");
static_assert(field_count<FluidState>() == 12,
              "FluidState changed: update the checkpoint codec and version");
// DomainInventory's 11th field, block_counters, is scratch: not saved.
static_assert(field_count<DomainInventory>() == 11,
              "DomainInventory changed: update the checkpoint codec and version");
static_assert(field_count<InventoryCounters>() == 5 && sizeof(InventoryCounters) == 40,
              "InventoryCounters changed: update the checkpoint codec and version");
static_assert(field_count<FluidBalance>() == 3 && sizeof(FluidBalance) == 88,
              "FluidBalance changed: update the checkpoint codec and version");
static_assert(field_count<CompensatedSum>() == 2 && sizeof(CompensatedSum) == 16,
              "CompensatedSum changed: update the checkpoint codec and version");
static_assert(field_count<PlatenSample>() == 10 && sizeof(PlatenSample) == 80,
              "PlatenSample changed: update the checkpoint codec and version");
static_assert(field_count<PlatenRecorder>() == 12,
              "PlatenRecorder changed: update the checkpoint codec and version");
static_assert(std::is_same_v<ParticlePair, std::pair<std::int32_t, std::int32_t>>,
              "ParticlePair changed: update the checkpoint codec and version");
static_assert(
    std::is_same_v<std::underlying_type_t<DomainKind>, std::uint8_t> &&
        std::is_same_v<decltype(DomainInventory::hit_floor), std::vector<std::uint8_t>> &&
        std::is_same_v<decltype(DomainInventory::saturated_dry), std::vector<std::uint8_t>>,
    "DomainInventory changed: update the checkpoint codec and version");

std::uint64_t fnv1a64(std::string_view bytes) {
    std::uint64_t hash = 14695981039346656037ull;
    for (const char c : bytes) {
        hash ^= static_cast<unsigned char>(c);
        hash *= 1099511628211ull;
    }
    return hash;
}

std::uint64_t case_fingerprint(const CaseConfig& config) {
    std::string text;
    auto it = std::back_inserter(text);
    for (const SchemaKey& key : case_schema().keys) {
        if (key.table() == "checkpoint" || key.path == "title")
            continue;
        const auto value = key.fetch(config);
        if (!value)
            fmt::format_to(it, "{}=unset\n", key.path);
        else if (const auto* real = std::get_if<double>(&*value))
            fmt::format_to(it, "{}=f{:016x}\n", key.path, std::bit_cast<std::uint64_t>(*real));
        else if (const auto* integer = std::get_if<std::int64_t>(&*value))
            fmt::format_to(it, "{}=i{}\n", key.path, *integer);
        else
            fmt::format_to(it, "{}=s{}\n", key.path, std::get<std::string>(*value));
    }
    return fnv1a64(text);
}

namespace {

// ---------------------------------------------------------------------------------
// Little-endian byte writer and bounds-checked reader
// ---------------------------------------------------------------------------------

class Writer {
  public:
    explicit Writer(std::string& out) : out_(out) {}
    template <class T> void unsigned_le(T value) {
        static_assert(std::is_unsigned_v<T>);
        for (std::size_t b = 0; b < sizeof(T); ++b)
            out_.push_back(static_cast<char>((value >> (8 * b)) & 0xff));
    }
    void u8(std::uint8_t v) { unsigned_le(v); }
    void u32(std::uint32_t v) { unsigned_le(v); }
    void u64(std::uint64_t v) { unsigned_le(v); }
    void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
    void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
    void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
    void boolean(bool v) { u8(v ? 1 : 0); }
    void vec2(Vec2 v) {
        f64(v.x);
        f64(v.y);
    }
    void count(std::size_t n) { u64(static_cast<std::uint64_t>(n)); }
    void text(std::string_view s) {
        count(s.size());
        out_.append(s);
    }
    template <class T, class F> void list(const std::vector<T>& items, F write_one) {
        count(items.size());
        for (const T& item : items)
            write_one(item);
    }

  private:
    std::string& out_;
};

struct Malformed {
    std::string what;
};

class Reader {
  public:
    explicit Reader(std::string_view bytes) : bytes_(bytes) {}
    std::size_t remaining() const { return bytes_.size() - at_; }
    template <class T> T unsigned_le() {
        need(sizeof(T), "a number");
        T value = 0;
        for (std::size_t b = 0; b < sizeof(T); ++b)
            value |= static_cast<T>(static_cast<unsigned char>(bytes_[at_ + b])) << (8 * b);
        at_ += sizeof(T);
        return value;
    }
    std::uint8_t u8() { return unsigned_le<std::uint8_t>(); }
    std::uint32_t u32() { return unsigned_le<std::uint32_t>(); }
    std::uint64_t u64() { return unsigned_le<std::uint64_t>(); }
    std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
    std::int64_t i64() { return static_cast<std::int64_t>(u64()); }
    double f64() { return std::bit_cast<double>(u64()); }
    bool boolean() {
        const std::uint8_t v = u8();
        if (v > 1)
            throw Malformed{fmt::format("a flag holds {} at byte {}", v, at_ - 1)};
        return v == 1;
    }
    template <class Enum> Enum enumeration(std::uint8_t count, const char* what) {
        const std::uint8_t v = u8();
        if (v >= count)
            throw Malformed{fmt::format("{} {} is out of range at byte {}", what, v, at_ - 1)};
        return static_cast<Enum>(v);
    }
    Vec2 vec2() {
        const double x = f64();
        return {x, f64()};
    }
    // A count of items of at least `item_size` bytes each, checked against what is left
    // so that a bad count never allocates.
    std::size_t count(std::size_t item_size, const char* what) {
        const std::uint64_t n = u64();
        if (item_size > 0 && n > remaining() / item_size)
            throw Malformed{
                fmt::format("{} {} cannot fit in the {} bytes left", what, n, remaining())};
        return static_cast<std::size_t>(n);
    }
    std::string text(const char* what) {
        const std::size_t n = count(1, what);
        std::string s(bytes_.substr(at_, n));
        at_ += n;
        return s;
    }
    template <class T, class F>
    void list(std::vector<T>& items, std::size_t item_size, const char* what, F read_one) {
        const std::size_t n = count(item_size, what);
        items.clear();
        items.reserve(n);
        for (std::size_t k = 0; k < n; ++k)
            items.push_back(read_one());
    }

  private:
    void need(std::size_t n, const char* what) {
        if (remaining() < n)
            throw Malformed{fmt::format("the payload ends inside {} at byte {}", what, at_)};
    }
    std::string_view bytes_;
    std::size_t at_ = 0;
};

// ---------------------------------------------------------------------------------
// The records
// ---------------------------------------------------------------------------------

void put(Writer& w, const PairForce& f) {
    w.vec2(f.force_on_j);
    w.f64(f.moment_i);
    w.f64(f.moment_j);
}
PairForce get_pair_force(Reader& r) {
    PairForce f;
    f.force_on_j = r.vec2();
    f.moment_i = r.f64();
    f.moment_j = r.f64();
    return f;
}

void put(Writer& w, const Particles& p) {
    w.count(p.size());
    for (const auto* field : {&p.position, &p.velocity, &p.force})
        for (Vec2 v : *field)
            w.vec2(v);
    for (const auto* field : {&p.radius, &p.mass, &p.inertia, &p.rotation, &p.spin, &p.moment})
        for (double v : *field)
            w.f64(v);
}
Particles get_particles(Reader& r) {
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

void put(Writer& w, const Walls& walls) {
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
Walls get_walls(Reader& r) {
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

void put(Writer& w, const Bond& b) {
    w.i32(b.i);
    w.i32(b.j);
    for (double v :
         {b.normal_stiffness, b.shear_stiffness, b.rotational_stiffness, b.normal_damping,
          b.shear_damping, b.rest_distance, b.width, b.shear_force, b.moment, b.normal_force})
        w.f64(v);
    w.boolean(b.intact);
    w.boolean(b.adjoining);
}
Bond get_bond(Reader& r) {
    Bond b;
    b.i = r.i32();
    b.j = r.i32();
    for (double* v :
         {&b.normal_stiffness, &b.shear_stiffness, &b.rotational_stiffness, &b.normal_damping,
          &b.shear_damping, &b.rest_distance, &b.width, &b.shear_force, &b.moment, &b.normal_force})
        *v = r.f64();
    b.intact = r.boolean();
    b.adjoining = r.boolean();
    return b;
}

void put(Writer& w, const Contact& c) {
    w.i32(c.i);
    w.i32(c.j);
    for (double v : {c.normal_stiffness, c.shear_stiffness, c.normal_damping, c.shear_damping,
                     c.width, c.shear_force, c.normal_force})
        w.f64(v);
    w.boolean(c.adjoining);
}
Contact get_contact(Reader& r) {
    Contact c;
    c.i = r.i32();
    c.j = r.i32();
    for (double* v : {&c.normal_stiffness, &c.shear_stiffness, &c.normal_damping, &c.shear_damping,
                      &c.width, &c.shear_force, &c.normal_force})
        *v = r.f64();
    c.adjoining = r.boolean();
    return c;
}

void put(Writer& w, const WallContact& c) {
    w.i32(c.particle);
    w.u8(static_cast<std::uint8_t>(c.side));
    for (double v : {c.normal_stiffness, c.shear_stiffness, c.normal_damping, c.shear_damping,
                     c.shear_force, c.normal_force})
        w.f64(v);
}
WallContact get_wall_contact(Reader& r) {
    WallContact c;
    c.particle = r.i32();
    c.side = r.enumeration<WallSide>(4, "wall side");
    for (double* v : {&c.normal_stiffness, &c.shear_stiffness, &c.normal_damping, &c.shear_damping,
                      &c.shear_force, &c.normal_force})
        *v = r.f64();
    return c;
}

void put(Writer& w, const Crack& c) {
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
Crack get_crack(Reader& r) {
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

void put(Writer& w, const CompensatedSum& s) {
    w.f64(s.sum);
    w.f64(s.compensation);
}
CompensatedSum get_compensated_sum(Reader& r) {
    CompensatedSum s;
    s.sum = r.f64();
    s.compensation = r.f64();
    return s;
}

// The domain arrays each carry their own count (checked equal by check_fluid).
void put(Writer& w, const DomainInventory& inv) {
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
DomainInventory get_inventory(Reader& r) {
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

void put(Writer& w, const FluidBalance& b) {
    put(w, b.injected);
    for (const CompensatedSum& side : b.outflow)
        put(w, side);
    w.f64(b.stored_at_start);
}
FluidBalance get_balance(Reader& r) {
    FluidBalance b;
    b.injected = get_compensated_sum(r);
    for (CompensatedSum& side : b.outflow)
        side = get_compensated_sum(r);
    b.stored_at_start = r.f64();
    return b;
}

void put(Writer& w, const FluidState& f) {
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
}
FluidState get_fluid_state(Reader& r) {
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
            throw Malformed{fmt::format("the fluid inventory's arrays differ in length ({} "
                                        "fluid volumes, but an array of {})",
                                        domains, size)};
    if (!f.enabled)
        return;
    if (f.network_position.size() != particles)
        throw Malformed{fmt::format("the fluid network was built at {} positions, but there are "
                                    "{} particles",
                                    f.network_position.size(), particles)};
    const auto check_id = [&](std::int32_t id, const char* what, std::size_t k) {
        if (id < 0 || static_cast<std::size_t>(id) >= particles)
            throw Malformed{fmt::format("{} {} names particle {} of {}", what, k, id, particles)};
    };
    for (std::size_t k = 0; k < f.network_pairs.size(); ++k) {
        check_id(f.network_pairs[k].first, "fluid network pair", k);
        check_id(f.network_pairs[k].second, "fluid network pair", k);
    }
    for (std::size_t k = 0; k < f.borehole_ring.size(); ++k)
        check_id(f.borehole_ring[k], "borehole ring entry", k);
}

void put(Writer& w, const SimulationState& s) {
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
SimulationState get_simulation_state(Reader& r) {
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

void put(Writer& w, const PlatenSample& s) {
    w.i64(s.step);
    for (double v : {s.time, s.axial_strain, s.lateral_strain, s.platen_force, s.axial_stress})
        w.f64(v);
    w.i64(s.cracks_tensile);
    w.i64(s.cracks_shear);
    w.f64(s.kinetic_energy);
    w.i64(s.intact_bonds);
}
PlatenSample get_sample(Reader& r) {
    PlatenSample s;
    s.step = r.i64();
    for (double* v :
         {&s.time, &s.axial_strain, &s.lateral_strain, &s.platen_force, &s.axial_stress})
        *v = r.f64();
    s.cracks_tensile = r.i64();
    s.cracks_shear = r.i64();
    s.kinetic_energy = r.f64();
    s.intact_bonds = r.i64();
    return s;
}

void put(Writer& w, const PlatenRecorder& p) {
    w.f64(p.height0);
    w.f64(p.width0);
    w.f64(p.loaded_width);
    w.list(p.gauge_left, [&](std::int32_t id) { w.i32(id); });
    w.list(p.gauge_right, [&](std::int32_t id) { w.i32(id); });
    w.f64(p.porosity);
    w.f64(p.stable_time_step);
    w.list(p.samples, [&](const PlatenSample& s) { put(w, s); });
    w.u64(static_cast<std::uint64_t>(p.peak_index));
    w.f64(p.peak_stress);
    w.text(p.stop_reason);
    w.f64(p.wall_seconds);
}
PlatenRecorder get_recorder(Reader& r) {
    PlatenRecorder p;
    p.height0 = r.f64();
    p.width0 = r.f64();
    p.loaded_width = r.f64();
    r.list(p.gauge_left, 4, "gauge size", [&] { return r.i32(); });
    r.list(p.gauge_right, 4, "gauge size", [&] { return r.i32(); });
    p.porosity = r.f64();
    p.stable_time_step = r.f64();
    r.list(p.samples, 80, "sample count", [&] { return get_sample(r); });
    p.peak_index = static_cast<std::size_t>(r.u64());
    p.peak_stress = r.f64();
    p.stop_reason = r.text("stop-reason length");
    p.wall_seconds = r.f64();
    return p;
}

// What the codec cannot see as malformed but the loop relies on.
void check_recorder(const PlatenRecorder& p, std::size_t particles) {
    if (!p.samples.empty() && p.peak_index >= p.samples.size())
        throw Malformed{fmt::format("the peak sample {} is past the {} samples", p.peak_index,
                                    p.samples.size())};
    for (const auto* gauge : {&p.gauge_left, &p.gauge_right})
        for (std::int32_t id : *gauge)
            if (id < 0 || static_cast<std::size_t>(id) >= particles)
                throw Malformed{
                    fmt::format("the lateral gauge names particle {} of {}", id, particles)};
}

std::uint64_t read_u64(std::string_view bytes, std::size_t at) {
    Reader r(bytes.substr(at, 8));
    return r.u64();
}

std::uint32_t read_u32(std::string_view bytes, std::size_t at) {
    Reader r(bytes.substr(at, 4));
    return r.u32();
}

} // namespace

std::string encode_checkpoint(const Checkpoint& checkpoint) {
    std::string payload;
    Writer p(payload);
    p.text(checkpoint.hfdem_version);
    put(p, checkpoint.simulation);
    put(p, checkpoint.recorder);

    std::string out;
    out.reserve(checkpoint_header_size + payload.size() + checkpoint_checksum_size);
    out.append(checkpoint_magic);
    Writer w(out);
    w.u32(checkpoint_format_version);
    w.u32(0);
    w.u64(checkpoint.case_fingerprint);
    w.count(payload.size());
    out.append(payload);
    w.u64(fnv1a64(out));
    return out;
}

Checkpoint decode_checkpoint(std::string_view bytes, std::uint64_t expected_fingerprint,
                             const std::string& file_name) {
    const auto refuse = [&](const std::string& reason) {
        return CheckpointError(fmt::format("checkpoint {} refused: {}", file_name, reason));
    };
    const std::size_t minimum = checkpoint_header_size + checkpoint_checksum_size;
    if (bytes.size() >= checkpoint_magic.size() &&
        bytes.substr(0, checkpoint_magic.size()) != checkpoint_magic)
        throw refuse("not an hfdem checkpoint (the file does not start with \"HFDEMCKP\")");
    if (bytes.size() < minimum)
        throw refuse(fmt::format("the file is truncated: {} bytes, shorter than the {}-byte "
                                 "header and checksum",
                                 bytes.size(), minimum));
    const std::uint32_t version = read_u32(bytes, 8);
    if (version != checkpoint_format_version)
        throw refuse(fmt::format(
            "format version {}, but this hfdem reads version {}: {}", version,
            checkpoint_format_version,
            version < checkpoint_format_version
                ? "it was written by an older hfdem, whose state this one cannot resume (start "
                  "the run again with --overwrite, or finish it with the hfdem that began it)"
                : "it was written by a newer hfdem"));
    const std::uint64_t payload_size = read_u64(bytes, 24);
    const std::uint64_t available = bytes.size() - minimum;
    if (payload_size > available)
        throw refuse(fmt::format("the file is truncated: {} bytes, the header announces {}",
                                 bytes.size(), payload_size + minimum));
    if (payload_size < available)
        throw refuse(fmt::format("{} bytes follow the checksum (the header announces {} bytes "
                                 "in all)",
                                 available - payload_size, payload_size + minimum));
    const std::size_t checked = checkpoint_header_size + static_cast<std::size_t>(payload_size);
    const std::uint64_t stored = read_u64(bytes, checked);
    const std::uint64_t computed = fnv1a64(bytes.substr(0, checked));
    if (stored != computed)
        throw refuse(fmt::format("checksum mismatch (stored {:016x}, computed {:016x}): the file "
                                 "is corrupt",
                                 stored, computed));
    const std::uint64_t fingerprint = read_u64(bytes, 16);
    if (fingerprint != expected_fingerprint)
        throw refuse(fmt::format(
            "it was written for another case (case fingerprint {:016x}, this case has "
            "{:016x}): a key that shapes the results differs (seed, material, geometry, "
            "loading, time step, output interval...)",
            fingerprint, expected_fingerprint));

    Checkpoint checkpoint;
    checkpoint.case_fingerprint = fingerprint;
    try {
        Reader r(bytes.substr(checkpoint_header_size, static_cast<std::size_t>(payload_size)));
        checkpoint.hfdem_version = r.text("version length");
        checkpoint.simulation = get_simulation_state(r);
        checkpoint.recorder = get_recorder(r);
        if (r.remaining() != 0)
            throw Malformed{fmt::format("{} bytes of the payload are left over", r.remaining())};
        check_fluid(checkpoint.simulation.fluid, checkpoint.simulation.particles.size());
        check_recorder(checkpoint.recorder, checkpoint.simulation.particles.size());
    } catch (const Malformed& m) {
        throw refuse("malformed payload: " + m.what);
    }
    return checkpoint;
}

void write_checkpoint(const std::filesystem::path& path, const Checkpoint& checkpoint) {
    write_file_atomically(path, encode_checkpoint(checkpoint));
}

Checkpoint read_checkpoint(const std::filesystem::path& path, std::uint64_t expected_fingerprint) {
    std::error_code error;
    if (!std::filesystem::exists(path, error))
        throw CheckpointError(
            fmt::format("no checkpoint to resume from: {} does not exist", path.string()));
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw CheckpointError(
            fmt::format("checkpoint {} refused: cannot open it for reading", path.string()));
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad())
        throw CheckpointError(fmt::format("checkpoint {} refused: read error", path.string()));
    return decode_checkpoint(bytes, expected_fingerprint, path.string());
}

} // namespace hfdem
