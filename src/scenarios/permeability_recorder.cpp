#include "scenarios/permeability_recorder.hpp"

#include "io/binary_codec.hpp"
#include "scenarios/recorder_codec.hpp"

#include <fmt/format.h>

namespace hfdem {

// The codec writes each record field by field: a record that grows fails here until
// the codec and permeability_section_version follow.
static_assert(aggregate_field_count<PermeabilitySample>() == 9 && sizeof(PermeabilitySample) == 72,
              "PermeabilitySample changed: update the permeability section's codec and version");
static_assert(aggregate_field_count<SteadyPhaseState>() == 7 &&
                  aggregate_field_count<SteadyFlow>() == 2 &&
                  aggregate_field_count<KineticSettling>() == 4 &&
                  aggregate_field_count<FlowGeometry>() == 4,
              "a phase's state changed: update the permeability section's codec and version");
static_assert(aggregate_field_count<PermeabilityRecorder>() == 15,
              "PermeabilityRecorder changed: update the permeability section's codec and version");

namespace {

void put(BinaryWriter& w, const PermeabilitySample& s) {
    w.u8(static_cast<std::uint8_t>(s.phase));
    w.i64(s.fluid_step);
    for (double v : {s.fluid_time, s.fluid_dt, s.inflow, s.outflow, s.permeability,
                     s.balance_relative_error, s.stored_volume})
        w.f64(v);
}
PermeabilitySample get_sample(BinaryReader& r) {
    PermeabilitySample s;
    s.phase = r.enumeration<PermeabilityPhase>(5, "permeability phase");
    s.fluid_step = r.i64();
    for (double* v : {&s.fluid_time, &s.fluid_dt, &s.inflow, &s.outflow, &s.permeability,
                      &s.balance_relative_error, &s.stored_volume})
        *v = r.f64();
    return s;
}

void put(BinaryWriter& w, const SteadyPhaseState& p) {
    w.i64(p.steps);
    for (double v : {p.dt, p.start_time, p.detector.tolerance, p.detector.previous_inflow, p.inflow,
                     p.outflow})
        w.f64(v);
    w.boolean(p.steady);
}
SteadyPhaseState get_steady_phase(BinaryReader& r) {
    SteadyPhaseState p;
    p.steps = r.i64();
    for (double* v : {&p.dt, &p.start_time, &p.detector.tolerance, &p.detector.previous_inflow,
                      &p.inflow, &p.outflow})
        *v = r.f64();
    p.steady = r.boolean();
    return p;
}

} // namespace

ScenarioSection permeability_section(const PermeabilityRecorder& p) {
    ScenarioSection section{
        std::string(permeability_section_name), permeability_section_version, {}};
    BinaryWriter w(section.bytes);
    w.u8(static_cast<std::uint8_t>(p.phase));
    w.f64(p.porosity);
    w.f64(p.stable_time_step);
    put_particle_ids(w, p.borehole_ring);
    put(w, p.confinement);
    for (double v :
         {p.geometry.length, p.geometry.height, p.geometry.thickness, p.geometry.pressure_drop})
        w.f64(v);
    w.list(p.samples, [&](const PermeabilitySample& s) { put(w, s); });
    put(w, p.frozen);
    w.f64(p.frozen_fluid_time);
    w.i64(p.settle_origin);
    w.i64(p.coupled_steps);
    w.f64(p.settling.fraction);
    w.i64(p.settling.min_checks);
    w.f64(p.settling.peak_energy);
    w.i64(p.settling.checks);
    w.boolean(p.skeleton_settled);
    put(w, p.settled);
    w.list(p.snapshots, [&](const SnapshotEntry& e) { put(w, e); });
    return section;
}

PermeabilityRecorder read_permeability_section(const Checkpoint& checkpoint,
                                               const std::string& file_name) {
    const std::size_t particles = checkpoint.simulation.particles.size();
    return decode_scenario_section(
        checkpoint.scenario, permeability_section_name, permeability_section_version, file_name,
        [&](BinaryReader& r) {
            PermeabilityRecorder p;
            p.phase = r.enumeration<PermeabilityPhase>(5, "permeability phase");
            p.porosity = r.f64();
            p.stable_time_step = r.f64();
            p.borehole_ring = get_particle_ids(r, particles, "the borehole ring");
            p.confinement = get_confinement(r);
            for (double* v : {&p.geometry.length, &p.geometry.height, &p.geometry.thickness,
                              &p.geometry.pressure_drop})
                *v = r.f64();
            r.list(p.samples, 65, "sample count", [&] { return get_sample(r); });
            p.frozen = get_steady_phase(r);
            p.frozen_fluid_time = r.f64();
            p.settle_origin = r.i64();
            p.coupled_steps = r.i64();
            p.settling.fraction = r.f64();
            p.settling.min_checks = r.i64();
            p.settling.peak_energy = r.f64();
            p.settling.checks = r.i64();
            p.skeleton_settled = r.boolean();
            p.settled = get_steady_phase(r);
            r.list(p.snapshots, 25, "snapshot count", [&] { return get_snapshot_entry(r); });
            return p;
        });
}

} // namespace hfdem
