#include "scenarios/hydrofrac_report.hpp"

#include "core/constants.hpp"
#include "io/summary.hpp"
#include "scenarios/summary_keys.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <iterator>
#include <numbers>

namespace hfdem {

std::string hydrofrac_timeseries_csv(const std::vector<HydrofracSample>& samples,
                                     double injection_time) {
    std::string csv = "time_s,time_since_injection_s,step,borehole_pressure_mpa,injected_volume_m3,"
                      "wall_left_stress_mpa,wall_right_stress_mpa,wall_bottom_stress_mpa,"
                      "wall_top_stress_mpa,cracks_tensile,cracks_shear,kinetic_energy_j,"
                      "fluid_stored_m3,fluid_outflow_m3,fluid_balance_relative_error\n";
    auto it = std::back_inserter(csv);
    for (const HydrofracSample& s : samples)
        fmt::format_to(it,
                       "{:.9g},{:.9g},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{},{},{:.6g},"
                       "{:.9g},{:.9g},{:.3g}\n",
                       s.time, s.time - injection_time, s.step, s.borehole_pressure / mpa,
                       s.injected, s.wall_stress[0] / mpa, s.wall_stress[1] / mpa,
                       s.wall_stress[2] / mpa, s.wall_stress[3] / mpa, s.cracks_tensile,
                       s.cracks_shear, s.kinetic_energy, s.fluid_stored, s.fluid_outflow,
                       s.balance_relative_error);
    return csv;
}

void add_sample_in_step_order(std::vector<HydrofracSample>& samples,
                              const HydrofracSample& sample) {
    const auto at =
        std::lower_bound(samples.begin(), samples.end(), sample.step,
                         [](const HydrofracSample& s, std::int64_t step) { return s.step < step; });
    if (at == samples.end() || at->step != sample.step)
        samples.insert(at, sample);
}

std::optional<double> fracture_azimuth(const CrackCatalogue& cracks) {
    if (cracks.size() < 2)
        return std::nullopt;
    double mx = 0.0, my = 0.0;
    for (const auto& c : cracks) {
        mx += c.position.x;
        my += c.position.y;
    }
    const double n = static_cast<double>(cracks.size());
    mx /= n;
    my /= n;
    double sxx = 0.0, syy = 0.0, sxy = 0.0;
    for (const auto& c : cracks) {
        const double dx = c.position.x - mx, dy = c.position.y - my;
        sxx += dx * dx;
        syy += dy * dy;
        sxy += dx * dy;
    }
    double angle = 0.5 * std::atan2(2.0 * sxy, sxx - syy) * 180.0 / std::numbers::pi;
    if (angle < 0.0)
        angle += 180.0;
    if (angle >= 180.0)
        angle -= 180.0;
    return angle;
}

FractureMoment fracture_moment_now(const Simulation& sim, double thickness) {
    const FluidCoupling& fluid = sim.fluid();
    const CrackOpening opening = crack_opening(sim.particles(), sim.bonds(), nullptr);
    FractureMoment m;
    m.step = sim.step_count();
    m.time = sim.time();
    m.borehole_pressure = fluid.borehole_pressure();
    if (opening.broken_pairs > 0)
        m.mean_crack_aperture = opening.mean_opening;
    m.saturated_area = saturated_area(fluid.inventory(), thickness, fluid.borehole_domain());
    return m;
}

double fall_after_peak(const std::vector<HydrofracSample>& samples, const PeakTracker& peak,
                       double final_pressure) {
    if (!(peak.value > 0.0))
        return 0.0;
    double lowest = final_pressure;
    for (const HydrofracSample& s : samples)
        if (s.time > peak.time)
            lowest = std::min(lowest, s.borehole_pressure);
    return std::max(0.0, 1.0 - lowest / peak.value);
}

namespace {

// The cracks of the catalogue formed in the steps before `step`, totalled.
struct CrackTotals {
    std::int64_t tensile = 0;
    std::int64_t shear = 0;
    double energy_tensile = 0.0; // J
    double energy_shear = 0.0;   // J
    double length = 0.0;         // m
};

CrackTotals crack_totals(const CrackCatalogue& cracks, std::int64_t before_step) {
    CrackTotals t;
    for (const auto& c : cracks) {
        if (c.step >= before_step)
            continue;
        if (c.mode == CrackMode::tensile) {
            ++t.tensile;
            t.energy_tensile += c.energy;
        } else {
            ++t.shear;
            t.energy_shear += c.energy;
        }
        t.length += c.length;
    }
    return t;
}

// A milestone of summary.json's "milestones": the moment and the catalogue's totals then.
nlohmann::ordered_json milestone_json(const FractureMoment& m, const CrackCatalogue& cracks,
                                      double injection_time) {
    const CrackTotals t = crack_totals(cracks, m.step);
    Summary s;
    s.value("step", m.step);
    s.quantity("time", m.time, unit::second);
    s.quantity("time_since_injection", m.time - injection_time, unit::second);
    s.quantity("borehole_pressure", m.borehole_pressure, unit::mpa);
    s.value("cracks_tensile", t.tensile);
    s.value("cracks_shear", t.shear);
    s.quantity("crack_energy_tensile", t.energy_tensile, unit::joule);
    s.quantity("crack_energy_shear", t.energy_shear, unit::joule);
    s.quantity("total_crack_length", t.length, unit::mm);
    s.quantity("mean_crack_aperture", m.mean_crack_aperture, unit::mm);
    s.quantity("saturated_area", m.saturated_area, unit::mm2);
    return std::move(s.json());
}

// The keys every hydrofrac summary starts with.
void common_keys(Summary& s, const CaseConfig& config, const Simulation& sim,
                 const HydrofracRecorder& rec) {
    add_specimen_keys(s, config, sim, rec.porosity);
}

void closing_keys(Summary& s, const CaseConfig& config, const Simulation& sim,
                  const HydrofracRecorder& rec, const RunEnd& end) {
    add_time_step_keys(s, config, sim, rec.stable_time_step);
    s.quantity("simulated_time", sim.time(), unit::second);
    s.quantity("wall_time", end.wall_seconds, unit::second);
    s.value("threads", end.threads);
    s.value("interrupted", end.stop_signal != 0);
    s.value("stop_reason", end.stop_reason);
}

ScenarioResult final_state(const Simulation& sim, const CaseConfig& config, Summary& s,
                           const RunEnd& end) {
    ScenarioResult r;
    r.summary = std::move(s.json());
    r.cracks = sim.cracks();
    r.particles = sim.particles();
    r.bonds = sim.bonds();
    r.thickness = config.rock.thickness;
    r.stop_signal = end.stop_signal;
    return r;
}

} // namespace

ScenarioResult hydrofrac_result(const CaseConfig& config, const Simulation& sim,
                                const HydrofracRecorder& rec, const FractureMoment& breakdown,
                                const RunEnd& end) {
    const FluidCoupling& fluid = sim.fluid();
    const FluidBalanceReport balance = fluid.balance_report();
    const CrackTotals all = crack_totals(sim.cracks(), sim.step_count());
    const std::int64_t tensile = all.tensile, shear = all.shear;
    const std::int64_t total = tensile + shear;
    // The first crack after injection (spec section 10's initiation): its step and time
    // are those at the start of the step in which the bond broke, its pressure the one
    // of that step's fluid stage.
    std::optional<Crack> first;
    if (rec.first_crack.index)
        first = sim.cracks()[*rec.first_crack.index];
    std::optional<double> first_distance;
    if (first) {
        const Vec2 d = first->position - config.packing.shape.centre();
        first_distance = std::sqrt(d.x * d.x + d.y * d.y);
    }
    const auto& front = rec.fluid_front;
    const auto at_boundary = [&](double value) {
        return front.step ? std::optional(value) : std::nullopt;
    };
    const CrackOpening& opening = rec.boundary_opening;
    const double fall = fall_after_peak(rec.samples, rec.peak, fluid.borehole_pressure());

    // The milestones (spec section 10's measurement points).
    auto milestones = nlohmann::ordered_json::object();
    const CrackCatalogue& cracks = sim.cracks();
    if (first) {
        FractureMoment m{first->step + 1, first->time, first->borehole_pressure, std::nullopt,
                         rec.initiation_saturated_area};
        if (rec.initiation_opening && rec.initiation_opening->broken_pairs > 0)
            m.mean_crack_aperture = rec.initiation_opening->mean_opening;
        milestones["initiation"] = milestone_json(m, cracks, rec.injection_time);
    } else {
        milestones["initiation"] = nullptr;
    }
    milestones["breakdown"] = milestone_json(breakdown, cracks, rec.injection_time);
    if (front.step) {
        FractureMoment m{*front.step, front.time, front.borehole_pressure, std::nullopt,
                         rec.boundary_saturated_area};
        if (opening.broken_pairs > 0)
            m.mean_crack_aperture = opening.mean_opening;
        milestones["fluid_at_boundary"] = milestone_json(m, cracks, rec.injection_time);
    } else {
        milestones["fluid_at_boundary"] = nullptr;
    }
    milestones["end"] =
        milestone_json(fracture_moment_now(sim, config.rock.thickness), cracks, rec.injection_time);

    Summary s;
    common_keys(s, config, sim, rec);
    s.value("domains", fluid.network().domain_count());
    s.value("channels", fluid.network().channels().size());
    s.quantity("confinement_x", config.confinement.stress_x, unit::mpa);
    s.quantity("confinement_y", config.confinement.stress_y, unit::mpa);
    s.value("confinement_steps", rec.confinement.steps);
    s.quantity("pressurizing_rate", config.injection.pressurizing_rate, unit::mpa_per_s);
    s.quantity("borehole_volume", rec.borehole_volume, unit::m3);
    s.quantity("injection_rate", rec.injection_rate, unit::m3_per_s);
    s.value("injection_start_step", rec.injection_step);
    s.quantity("injection_start_time", rec.injection_time, unit::second);
    s.quantity("crack_initiation_pressure",
               first ? std::optional(first->borehole_pressure) : std::nullopt, unit::mpa);
    // Times on the run's clock (that of cracks.csv, timeseries.csv and snapshots.pvd), and
    // since the start of injection.
    s.quantity("crack_initiation_time", first ? std::optional(first->time) : std::nullopt,
               unit::second);
    s.quantity("crack_initiation_time_since_injection",
               first ? std::optional(first->time - rec.injection_time) : std::nullopt,
               unit::second);
    s.quantity("first_crack_distance_from_centre", first_distance, unit::mm);
    s.value("crack_initiation_step", first ? nlohmann::ordered_json(first->step) : nullptr);
    // The peak of the borehole pressure; a breakdown only once the pressure has fallen
    // clearly below it afterwards, a censored maximum otherwise.
    s.quantity("breakdown_pressure", rec.peak.value, unit::mpa);
    s.value("breakdown_confirmed", fall > config.injection.breakdown_confirmation_drop);
    s.value("pressure_fall_after_peak_percent", 100.0 * fall);
    s.value("breakdown_step", rec.peak.step);
    s.quantity("breakdown_time", rec.peak.time, unit::second);
    s.quantity("breakdown_time_since_injection", rec.peak.time - rec.injection_time, unit::second);
    s.quantity("final_borehole_pressure", fluid.borehole_pressure(), unit::mpa);
    s.value("cracks_before_injection", rec.cracks_before);
    s.value("cracks_tensile", tensile);
    s.value("cracks_shear", shear);
    s.value("tensile_percent",
            total > 0 ? 100.0 * static_cast<double>(tensile) / static_cast<double>(total) : 0.0);
    s.quantity("crack_energy_tensile", all.energy_tensile, unit::joule);
    s.quantity("crack_energy_shear", all.energy_shear, unit::joule);
    s.quantity("total_crack_length", all.length, unit::mm);
    s.quantity("fracture_azimuth", fracture_azimuth(sim.cracks()), unit::degree);
    // Spec section 10: the fluid front and the crack aperture when it reaches the outline.
    s.value("fluid_at_boundary_step", front.step ? nlohmann::ordered_json(*front.step) : nullptr);
    s.quantity("fluid_at_boundary_time", at_boundary(front.time), unit::second);
    s.quantity("fluid_at_boundary_time_since_injection",
               at_boundary(front.time - rec.injection_time), unit::second);
    s.quantity("fluid_at_boundary_borehole_pressure", at_boundary(front.borehole_pressure),
               unit::mpa);
    s.value("broken_pairs_at_boundary",
            front.step ? nlohmann::ordered_json(opening.broken_pairs) : nullptr);
    s.quantity("mean_crack_aperture_at_boundary",
               front.step && opening.broken_pairs > 0 ? std::optional(opening.mean_opening)
                                                      : std::nullopt,
               unit::mm);
    s.quantity("mean_crack_channel_aperture_at_boundary",
               front.step && opening.channels > 0 ? std::optional(opening.mean_channel_aperture)
                                                  : std::nullopt,
               unit::mm);
    s.quantity("saturated_area_before_injection", rec.saturated_area_before, unit::mm2);
    s.quantity("saturated_area_at_initiation",
               first ? std::optional(rec.initiation_saturated_area) : std::nullopt, unit::mm2);
    s.quantity("saturated_area_at_boundary",
               front.step ? rec.boundary_saturated_area : std::nullopt, unit::mm2);
    s.value("milestones", std::move(milestones));
    s.quantity("kirsch_rms_error", rec.kirsch_rms_error, unit::mpa);
    s.value("kirsch_values", rec.kirsch_values);
    s.quantity("stress_map_spacing", config.output.stress_map_spacing, unit::mm);
    auto snapshots = nlohmann::ordered_json::array();
    for (const SnapshotEntry& snap : rec.snapshots)
        snapshots.push_back({{"label", snap.label},
                             {"step", snap.step},
                             {"time_s", snap.time},
                             {"time_since_injection_s", snap.time - rec.injection_time}});
    s.value("snapshots", std::move(snapshots));
    s.quantity("injected_volume", balance.injected, unit::m3);
    s.quantity("fluid_stored_change", balance.stored_change, unit::m3);
    s.quantity("fluid_outflow", balance.total_outflow, unit::m3);
    s.value("fluid_balance_relative_error", balance.relative_error);
    s.quantity("fluid_balance_residual", balance.residual, unit::m3);
    s.value("fluid_scheme", fluid_scheme_name(fluid.parameters().solver.scheme));
    s.quantity("viscosity", config.fluid.fluid.viscosity, unit::pa_s);
    closing_keys(s, config, sim, rec, end);
    ScenarioResult r = final_state(sim, config, s, end);
    r.timeseries_csv = hydrofrac_timeseries_csv(rec.samples, rec.injection_time);
    r.injection_time = rec.injection_time;
    r.snapshots = rec.snapshots;
    return r;
}

ScenarioResult confinement_partial_result(const CaseConfig& config, const Simulation& sim,
                                          const HydrofracRecorder& rec, const RunEnd& end) {
    Summary s;
    common_keys(s, config, sim, rec);
    s.value("phase", "confinement");
    s.quantity("confinement_x", config.confinement.stress_x, unit::mpa);
    s.quantity("confinement_y", config.confinement.stress_y, unit::mpa);
    s.value("confinement_steps", rec.confinement.steps);
    closing_keys(s, config, sim, rec, end);
    ScenarioResult r = final_state(sim, config, s, end);
    r.timeseries_csv = hydrofrac_timeseries_csv({}, 0.0);
    return r;
}

} // namespace hfdem
