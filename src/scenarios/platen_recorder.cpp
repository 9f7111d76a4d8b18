#include "scenarios/platen_recorder.hpp"

#include "io/binary_codec.hpp"
#include "io/state_codec.hpp"
#include "scenarios/recorder_codec.hpp"

#include <fmt/format.h>

namespace hfdem {

namespace {

void put(BinaryWriter& w, const PlatenSample& s) {
    w.i64(s.step);
    for (double v : {s.time, s.axial_strain, s.lateral_strain, s.platen_force, s.axial_stress})
        w.f64(v);
    w.i64(s.cracks_tensile);
    w.i64(s.cracks_shear);
    w.f64(s.kinetic_energy);
    w.i64(s.intact_bonds);
    w.f64(s.gauge_axial_strain);
    w.f64(s.gauge_lateral_strain);
}
PlatenSample get_sample(BinaryReader& r) {
    PlatenSample s;
    s.step = r.i64();
    for (double* v :
         {&s.time, &s.axial_strain, &s.lateral_strain, &s.platen_force, &s.axial_stress})
        *v = r.f64();
    s.cracks_tensile = r.i64();
    s.cracks_shear = r.i64();
    s.kinetic_energy = r.f64();
    s.intact_bonds = r.i64();
    s.gauge_axial_strain = r.f64();
    s.gauge_lateral_strain = r.f64();
    return s;
}

void put_recorder(BinaryWriter& w, const PlatenRecorder& p) {
    w.f64(p.height0);
    w.f64(p.width0);
    w.f64(p.loaded_width);
    put_particle_ids(w, p.gauge_left);
    put_particle_ids(w, p.gauge_right);
    put_particle_ids(w, p.gauge_region);
    w.list(p.gauge_reference, [&](Vec2 x) {
        w.f64(x.x);
        w.f64(x.y);
    });
    w.f64(p.porosity);
    w.f64(p.stable_time_step);
    w.list(p.samples, [&](const PlatenSample& s) { put(w, s); });
    put(w, p.peak);
    w.text(p.stop_reason);
    put_simulation_state(w, p.peak_state);
}
PlatenRecorder get_recorder(BinaryReader& r, std::size_t particles) {
    PlatenRecorder p;
    p.height0 = r.f64();
    p.width0 = r.f64();
    p.loaded_width = r.f64();
    p.gauge_left = get_particle_ids(r, particles, "the lateral gauge");
    p.gauge_right = get_particle_ids(r, particles, "the lateral gauge");
    p.gauge_region = get_particle_ids(r, particles, "the gauge region");
    r.list(p.gauge_reference, 16, "gauge reference count", [&] {
        Vec2 x;
        x.x = r.f64();
        x.y = r.f64();
        return x;
    });
    p.porosity = r.f64();
    p.stable_time_step = r.f64();
    r.list(p.samples, 96, "sample count", [&] { return get_sample(r); });
    p.peak = get_peak(r);
    p.stop_reason = r.text("stop-reason length");
    p.peak_state = get_simulation_state(r);
    return p;
}

// What the codec cannot see as malformed but the loop relies on.
void check(const PlatenRecorder& p, std::size_t particles) {
    if (p.peak.step < 0 ||
        (!p.samples.empty() && static_cast<std::size_t>(p.peak.step) >= p.samples.size()))
        throw MalformedData{fmt::format("the peak sample {} is not among the {} samples",
                                        p.peak.step, p.samples.size())};
    if (p.gauge_reference.size() != p.gauge_region.size())
        throw MalformedData{fmt::format("the gauge region has {} particles but {} reference "
                                        "positions",
                                        p.gauge_region.size(), p.gauge_reference.size())};
    if (!p.samples.empty() && p.peak_state.particles.size() != particles)
        throw MalformedData{fmt::format("the peak's state holds {} particles, not {}",
                                        p.peak_state.particles.size(), particles)};
}

} // namespace

static_assert(aggregate_field_count<PlatenSample>() == 12 && sizeof(PlatenSample) == 96,
              "PlatenSample changed: update the checkpoint codec and version");
static_assert(aggregate_field_count<PlatenRecorder>() == 13,
              "PlatenRecorder changed: update the checkpoint codec and version");

ScenarioSection platen_section(const PlatenRecorder& recorder) {
    ScenarioSection section{std::string(platen_section_name), platen_section_version, {}};
    BinaryWriter w(section.bytes);
    put_recorder(w, recorder);
    return section;
}

PlatenRecorder read_platen_section(const ScenarioSection& section, std::size_t particles,
                                   const std::string& file_name) {
    return decode_scenario_section(section, platen_section_name, platen_section_version, file_name,
                                   [&](BinaryReader& r) {
                                       PlatenRecorder recorder = get_recorder(r, particles);
                                       check(recorder, particles);
                                       return recorder;
                                   });
}

} // namespace hfdem
