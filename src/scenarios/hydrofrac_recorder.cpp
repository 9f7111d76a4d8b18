#include "scenarios/hydrofrac_recorder.hpp"

#include "io/binary_codec.hpp"
#include "io/state_codec.hpp"
#include "scenarios/recorder_codec.hpp"

#include <fmt/format.h>

namespace hfdem {

// The codec writes each record field by field: a record that grows fails here until
// the codec and hydrofrac_section_version follow.
static_assert(aggregate_field_count<HydrofracSample>() == 11 && sizeof(HydrofracSample) == 112,
              "HydrofracSample changed: update the hydrofrac section's codec and version");
static_assert(aggregate_field_count<HydrofracRecorder>() == 28,
              "HydrofracRecorder changed: update the hydrofrac section's codec and version");
static_assert(aggregate_field_count<CrackNearEdge>() == 5 &&
                  aggregate_field_count<FirstCrack>() == 2 &&
                  aggregate_field_count<CrackCounts>() == 2 &&
                  aggregate_field_count<CrackOpening>() == 4,
              "a detector changed: update the hydrofrac section's codec and version");

namespace {

void put(BinaryWriter& w, const HydrofracSample& s) {
    w.i64(s.step);
    for (double v : {s.time, s.borehole_pressure, s.injected})
        w.f64(v);
    for (double v : s.wall_stress)
        w.f64(v);
    w.i64(s.cracks_tensile);
    w.i64(s.cracks_shear);
    for (double v : {s.kinetic_energy, s.fluid_stored, s.fluid_outflow, s.balance_relative_error})
        w.f64(v);
}
HydrofracSample get_sample(BinaryReader& r) {
    HydrofracSample s;
    s.step = r.i64();
    for (double* v : {&s.time, &s.borehole_pressure, &s.injected})
        *v = r.f64();
    for (double& v : s.wall_stress)
        v = r.f64();
    s.cracks_tensile = r.i64();
    s.cracks_shear = r.i64();
    for (double* v :
         {&s.kinetic_energy, &s.fluid_stored, &s.fluid_outflow, &s.balance_relative_error})
        *v = r.f64();
    return s;
}

void put(BinaryWriter& w, const CrackOpening& o) {
    w.u64(o.broken_pairs);
    w.f64(o.mean_opening);
    w.u64(o.channels);
    w.f64(o.mean_channel_aperture);
}
CrackOpening get_crack_opening(BinaryReader& r) {
    CrackOpening o;
    o.broken_pairs = static_cast<std::size_t>(r.u64());
    o.mean_opening = r.f64();
    o.channels = static_cast<std::size_t>(r.u64());
    o.mean_channel_aperture = r.f64();
    return o;
}

// A saved state, or a mark that it is the checkpoint's own engine state.
void put_state(BinaryWriter& w, const SimulationState& state, bool is_current) {
    w.boolean(is_current);
    if (!is_current)
        put_simulation_state(w, state);
}
SimulationState get_state(BinaryReader& r, const SimulationState& current) {
    return r.boolean() ? current : get_simulation_state(r);
}

void put(BinaryWriter& w, const HydrofracRecorder& h, std::int64_t current_step) {
    w.u8(static_cast<std::uint8_t>(h.phase));
    w.f64(h.porosity);
    w.f64(h.stable_time_step);
    put_particle_ids(w, h.borehole_ring);
    put(w, h.confinement);
    w.i64(h.injection_step);
    w.f64(h.injection_time);
    w.i64(h.cracks_before);
    for (double v : {h.borehole_volume, h.injection_rate, h.kirsch_rms_error})
        w.f64(v);
    w.i32(h.kirsch_values);
    w.f64(h.saturated_area_before);
    w.list(h.samples, [&](const HydrofracSample& s) { put(w, s); });
    put(w, h.peak);
    w.i64(h.counts.tensile);
    w.i64(h.counts.shear);
    w.u64(h.first_crack.catalogue_start);
    put_optional_index(w, h.first_crack.index);
    w.f64(h.initiation_saturated_area);
    w.boolean(h.initiation_opening.has_value());
    if (h.initiation_opening)
        put(w, *h.initiation_opening);
    for (double v : {h.edge.width, h.edge.height, h.edge.distance})
        w.f64(v);
    w.u64(h.edge.checked);
    put_optional_index(w, h.edge.index);
    w.boolean(h.fluid_front.step.has_value());
    w.i64(h.fluid_front.step.value_or(0));
    w.f64(h.fluid_front.time);
    w.f64(h.fluid_front.borehole_pressure);
    put(w, h.boundary_opening);
    w.boolean(h.boundary_saturated_area.has_value());
    w.f64(h.boundary_saturated_area.value_or(0.0));
    w.text(h.stop_reason);
    put_state(w, h.interval_state, h.interval_state.step == current_step);
    // While the peak is in the current interval its state is the interval's start.
    put_state(w, h.peak_state, h.peak_in_interval);
    w.boolean(h.peak_in_interval);
    w.list(h.snapshots, [&](const SnapshotEntry& e) { put(w, e); });
}

HydrofracRecorder get_recorder(BinaryReader& r, const SimulationState& current) {
    HydrofracRecorder h;
    h.phase = r.enumeration<HydrofracPhase>(3, "hydrofrac phase");
    h.porosity = r.f64();
    h.stable_time_step = r.f64();
    h.borehole_ring = get_particle_ids(r, current.particles.size(), "the borehole ring");
    h.confinement = get_confinement(r);
    h.injection_step = r.i64();
    h.injection_time = r.f64();
    h.cracks_before = r.i64();
    for (double* v : {&h.borehole_volume, &h.injection_rate, &h.kirsch_rms_error})
        *v = r.f64();
    h.kirsch_values = r.i32();
    h.saturated_area_before = r.f64();
    r.list(h.samples, 112, "sample count", [&] { return get_sample(r); });
    h.peak = get_peak(r);
    h.counts.tensile = r.i64();
    h.counts.shear = r.i64();
    h.first_crack.catalogue_start = static_cast<std::size_t>(r.u64());
    h.first_crack.index = get_optional_index(r);
    h.initiation_saturated_area = r.f64();
    if (r.boolean())
        h.initiation_opening = get_crack_opening(r);
    for (double* v : {&h.edge.width, &h.edge.height, &h.edge.distance})
        *v = r.f64();
    h.edge.checked = static_cast<std::size_t>(r.u64());
    h.edge.index = get_optional_index(r);
    const bool at_boundary = r.boolean();
    const std::int64_t boundary_step = r.i64();
    if (at_boundary)
        h.fluid_front.step = boundary_step;
    h.fluid_front.time = r.f64();
    h.fluid_front.borehole_pressure = r.f64();
    h.boundary_opening = get_crack_opening(r);
    const bool area_known = r.boolean();
    const double area = r.f64();
    if (area_known)
        h.boundary_saturated_area = area;
    h.stop_reason = r.text("stop-reason length");
    h.interval_state = get_state(r, current);
    const bool peak_state_is_interval = r.boolean() ? true : false;
    if (!peak_state_is_interval)
        h.peak_state = get_simulation_state(r);
    h.peak_in_interval = r.boolean();
    if (peak_state_is_interval)
        h.peak_state = h.interval_state;
    r.list(h.snapshots, 25, "snapshot count", [&] { return get_snapshot_entry(r); });
    return h;
}

// What the codec cannot see as malformed but the loop relies on.
void check(const HydrofracRecorder& h, const SimulationState& current) {
    const std::size_t cracks = current.cracks.size();
    if (h.counts.counted() > cracks || h.edge.checked > cracks ||
        h.first_crack.catalogue_start > cracks)
        throw MalformedData{fmt::format("its detectors have seen more cracks than the {} of the "
                                        "catalogue",
                                        cracks)};
    if (h.phase != HydrofracPhase::confinement && h.samples.empty())
        throw MalformedData{"it holds no samples of the injection"};
    for (const SimulationState* s : {&h.interval_state, &h.peak_state})
        if (h.phase != HydrofracPhase::confinement &&
            (s->step > current.step || s->particles.size() != current.particles.size()))
            throw MalformedData{"a saved state is not one of this run's past"};
}

} // namespace

ScenarioSection hydrofrac_section(const HydrofracRecorder& recorder, std::int64_t current_step) {
    ScenarioSection section{std::string(hydrofrac_section_name), hydrofrac_section_version, {}};
    BinaryWriter w(section.bytes);
    put(w, recorder, current_step);
    return section;
}

HydrofracRecorder read_hydrofrac_section(const Checkpoint& checkpoint,
                                         const std::string& file_name) {
    return decode_scenario_section(checkpoint.scenario, hydrofrac_section_name,
                                   hydrofrac_section_version, file_name, [&](BinaryReader& r) {
                                       HydrofracRecorder h = get_recorder(r, checkpoint.simulation);
                                       check(h, checkpoint.simulation);
                                       return h;
                                   });
}

} // namespace hfdem
