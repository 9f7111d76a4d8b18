#include "scenarios/recorder_codec.hpp"

#include <fmt/format.h>

namespace hfdem {

// The codec writes each record field by field: a record that grows fails here until
// the codec and the sections' versions follow.
static_assert(aggregate_field_count<ConfinementState>() == 10,
              "ConfinementState changed: update the recorders' codec and versions");
static_assert(aggregate_field_count<ConfinementEquilibrium>() == 4,
              "ConfinementEquilibrium changed: update the recorders' codec and versions");
static_assert(aggregate_field_count<PeakTracker>() == 3 && sizeof(PeakTracker) == 24,
              "PeakTracker changed: update the recorders' codec and versions");
static_assert(aggregate_field_count<SnapshotEntry>() == 4,
              "SnapshotEntry changed: update the recorders' codec and versions");

void put(BinaryWriter& w, const ConfinementState& c) {
    w.boolean(c.active);
    w.i64(c.origin);
    w.i64(c.steps);
    w.i64(c.burst_end);
    w.f64(c.burst_ramp);
    for (double v : c.start_position)
        w.f64(v);
    w.f64(c.equilibrium.tolerance);
    w.f64(c.equilibrium.kinetic_fraction);
    w.i64(c.equilibrium.checks_in_a_row);
    w.i64(c.equilibrium.in_a_row);
    w.boolean(c.converged);
    w.f64(c.worst_relative_error);
    w.f64(c.kinetic_to_work);
}
ConfinementState get_confinement(BinaryReader& r) {
    ConfinementState c;
    c.active = r.boolean();
    c.origin = r.i64();
    c.steps = r.i64();
    c.burst_end = r.i64();
    c.burst_ramp = r.f64();
    for (double& v : c.start_position)
        v = r.f64();
    c.equilibrium.tolerance = r.f64();
    c.equilibrium.kinetic_fraction = r.f64();
    c.equilibrium.checks_in_a_row = r.i64();
    c.equilibrium.in_a_row = r.i64();
    c.converged = r.boolean();
    c.worst_relative_error = r.f64();
    c.kinetic_to_work = r.f64();
    return c;
}

void put_optional_index(BinaryWriter& w, const std::optional<std::size_t>& index) {
    w.boolean(index.has_value());
    w.u64(index.value_or(0));
}
std::optional<std::size_t> get_optional_index(BinaryReader& r) {
    const bool present = r.boolean();
    const std::uint64_t value = r.u64();
    return present ? std::optional<std::size_t>(value) : std::nullopt;
}

void put(BinaryWriter& w, const PeakTracker& p) {
    w.f64(p.value);
    w.i64(p.step);
    w.f64(p.time);
}
PeakTracker get_peak(BinaryReader& r) {
    PeakTracker p;
    p.value = r.f64();
    p.step = r.i64();
    p.time = r.f64();
    return p;
}

void put(BinaryWriter& w, const SnapshotEntry& e) {
    w.text(e.label);
    w.f64(e.time);
    w.i64(e.step);
    w.u8(e.parts);
}
SnapshotEntry get_snapshot_entry(BinaryReader& r) {
    SnapshotEntry e;
    e.label = r.text("snapshot label length");
    e.time = r.f64();
    e.step = r.i64();
    e.parts = r.u8();
    return e;
}

void put_particle_ids(BinaryWriter& w, const std::vector<std::int32_t>& ids) {
    w.list(ids, [&](std::int32_t id) { w.i32(id); });
}

std::vector<std::int32_t> get_particle_ids(BinaryReader& r, std::size_t particles,
                                           const char* what) {
    std::vector<std::int32_t> ids;
    r.list(ids, 4, what, [&] { return r.i32(); });
    for (const std::int32_t id : ids)
        if (id < 0 || static_cast<std::size_t>(id) >= particles)
            throw MalformedData{fmt::format("{} names particle {} of {}", what, id, particles)};
    return ids;
}

} // namespace hfdem
