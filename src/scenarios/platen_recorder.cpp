#include "scenarios/platen_recorder.hpp"

#include "io/binary_codec.hpp"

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
    return s;
}

void put_recorder(BinaryWriter& w, const PlatenRecorder& p) {
    w.f64(p.height0);
    w.f64(p.width0);
    w.f64(p.loaded_width);
    w.list(p.gauge_left, [&](std::int32_t id) { w.i32(id); });
    w.list(p.gauge_right, [&](std::int32_t id) { w.i32(id); });
    w.f64(p.porosity);
    w.f64(p.stable_time_step);
    w.list(p.samples, [&](const PlatenSample& s) { put(w, s); });
    w.f64(p.peak.value);
    w.i64(p.peak.step);
    w.f64(p.peak.time);
    w.text(p.stop_reason);
}
PlatenRecorder get_recorder(BinaryReader& r) {
    PlatenRecorder p;
    p.height0 = r.f64();
    p.width0 = r.f64();
    p.loaded_width = r.f64();
    r.list(p.gauge_left, 4, "gauge size", [&] { return r.i32(); });
    r.list(p.gauge_right, 4, "gauge size", [&] { return r.i32(); });
    p.porosity = r.f64();
    p.stable_time_step = r.f64();
    r.list(p.samples, 80, "sample count", [&] { return get_sample(r); });
    p.peak.value = r.f64();
    p.peak.step = r.i64();
    p.peak.time = r.f64();
    p.stop_reason = r.text("stop-reason length");
    return p;
}

// What the codec cannot see as malformed but the loop relies on.
void check(const PlatenRecorder& p, std::size_t particles) {
    if (p.peak.step < 0 ||
        (!p.samples.empty() && static_cast<std::size_t>(p.peak.step) >= p.samples.size()))
        throw MalformedData{fmt::format("the peak sample {} is not among the {} samples",
                                        p.peak.step, p.samples.size())};
    for (const auto* gauge : {&p.gauge_left, &p.gauge_right})
        for (std::int32_t id : *gauge)
            if (id < 0 || static_cast<std::size_t>(id) >= particles)
                throw MalformedData{
                    fmt::format("the lateral gauge names particle {} of {}", id, particles)};
}

} // namespace

static_assert(aggregate_field_count<PlatenSample>() == 10 && sizeof(PlatenSample) == 80,
              "PlatenSample changed: update the checkpoint codec and version");
static_assert(aggregate_field_count<PlatenRecorder>() == 10,
              "PlatenRecorder changed: update the checkpoint codec and version");

static_assert(aggregate_field_count<PeakTracker>() == 3 && sizeof(PeakTracker) == 24,
              "PeakTracker changed: update the recorders' codecs and versions");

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
                                       PlatenRecorder recorder = get_recorder(r);
                                       check(recorder, particles);
                                       return recorder;
                                   });
}

} // namespace hfdem
