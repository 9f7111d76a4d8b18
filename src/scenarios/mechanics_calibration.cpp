#include "scenarios/mechanics_calibration.hpp"

#include "core/constants.hpp"
#include "core/error.hpp"
#include "io/case_values.hpp"
#include "scenarios/calibration_updates.hpp"
#include "scenarios/platen_test.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <fmt/format.h>
#include <limits>
#include <thread>

namespace hfdem {

namespace {

// Each fitted value is rounded to this many significant digits, so that the [rock] table
// printed at the end is exactly what ran.
constexpr int parameter_digits = 4;

// The four rock keys the calibration fits, in the order of MicroParameters.
constexpr std::array<const char*, 4> parameter_keys = {
    "rock.young_modulus_gpa", "rock.stiffness_ratio", "rock.tensile_strength_mpa",
    "rock.shear_strength_mpa"};

double target_value(const MechanicsTargets& t, std::size_t k) {
    const std::array<double, 4> v = {t.young_modulus, t.poisson_ratio, t.ucs, t.tensile_strength};
    return v[k];
}

std::optional<double> response_value(const MechanicsResponse& r, std::size_t k) {
    const std::array<std::optional<double>, 4> v = {r.young_modulus, r.poisson_ratio, r.ucs,
                                                    r.tensile_strength};
    return v[k];
}

// The value in the unit its JSON key names (GPa, MPa, or none).
double in_key_unit(std::size_t k, double si) {
    const std::array<double, 4> unit = {gpa, 1.0, mpa, mpa};
    return si / unit[k];
}

bool complete(const MechanicsResponse& r) {
    return r.young_modulus && r.poisson_ratio && r.ucs && r.tensile_strength;
}

// |measured / target - 1| of each target; infinity where not measured.
std::array<double, 4> misfits(const MechanicsResponse& r, const MechanicsTargets& t) {
    std::array<double, 4> e{};
    for (std::size_t k = 0; k < 4; ++k) {
        const auto v = response_value(r, k);
        e[k] = v ? std::abs(relative_error(*v, target_value(t, k)))
                 : std::numeric_limits<double>::infinity();
    }
    return e;
}

// Every reachable target within `tolerance` (an unreachable one is left out).
bool reachable_within(const MechanicsResponse& r, const MechanicsTargets& t,
                      const std::array<bool, 4>& reachable, double tolerance) {
    const auto e = misfits(r, t);
    for (std::size_t k = 0; k < 4; ++k)
        if (reachable[k] && !(e[k] <= tolerance))
            return false;
    return true;
}

CaseConfig search_case_of(const CaseConfig& ucs, double scale) {
    CaseConfig c = ucs;
    c.packing.shape.width *= scale;
    c.packing.shape.height *= scale;
    c.title = fmt::format("{} (calibration search size, x {})", ucs.title, scale);
    return c;
}

struct RunJob {
    CalibrationTest test;
    CalibrationSize size;
    CaseConfig config;
    ElasticReading reading = ElasticReading::pre_crack;
};

struct JobOutcome {
    MechanicsRun run;
    int stop_signal = 0;
};

// The UCS test's E and nu as the calibration reads them (docs/calibration.md, "What is
// fitted"): the case's elastic fit ended at the first bond failure, where the structure
// of the model holds (E proportional to E_p, nu a function of alpha); and the case's own
// 10-50 % reading, which `hfdem run` reports, for the record.
void read_ucs_test(const PlatenTestRun& test, const CaseConfig& config, ElasticReading reading,
                   MechanicsRun& r) {
    const auto& samples = test.samples;
    const double peak = samples[test.peak_index].axial_stress;
    std::size_t first = samples.size();
    for (std::size_t k = 0; k < samples.size(); ++k)
        if (samples[k].cracks_tensile + samples[k].cracks_shear > 0) {
            first = k;
            break;
        }
    const double first_crack = first == 0 ? 0.0 : samples[first - 1].axial_stress / peak;
    const LoadingConfig& loading = config.loading;
    const auto window =
        pre_crack_window(loading.elastic_fit_low, loading.elastic_fit_high, first_crack);
    const ElasticWindow used =
        window && reading == ElasticReading::pre_crack
            ? *window
            : ElasticWindow{loading.elastic_fit_low, loading.elastic_fit_high};
    const ElasticFit fit = fit_elastic(samples, test.peak_index, used.low, used.high);
    const ElasticFit standard =
        fit_elastic(samples, test.peak_index, loading.elastic_fit_low, loading.elastic_fit_high);
    if (!fit.valid)
        throw SimulationError(fmt::format(
            "calibrate mechanics: the UCS test of {} has no elastic part between {} and {} of "
            "its peak stress {:.4g} MPa to read E and nu from; its parameters cannot be "
            "updated from it",
            config.source_file, used.low, used.high, peak / mpa));
    r.results.young_modulus = fit.young_modulus;
    r.results.poisson_ratio = fit.poisson_ratio;
    r.results.ucs = peak;
    r.elastic_window = {used.low, used.high};
    if (standard.valid)
        r.standard_fit = {standard.young_modulus, standard.poisson_ratio};
}

JobOutcome execute(const RunJob& job, const RunOptions& options) {
    JobOutcome o;
    MechanicsRun& r = o.run;
    r.test = job.test;
    r.size = job.size;
    r.shape = job.config.packing.shape;
    r.parameters = parameters_of(job.config);
    const auto start = std::chrono::steady_clock::now();
    if (job.test == CalibrationTest::ucs) {
        const PlatenTestRun test = run_platen_test(job.config, options);
        if ((o.stop_signal = test.result.stop_signal) != 0)
            return o; // a partial test is no measurement
        r.particles = test.result.summary.at("particles").get<std::size_t>();
        read_ucs_test(test, job.config, job.reading, r);
    } else {
        const ScenarioResult result = run_brazilian(job.config, options);
        if ((o.stop_signal = result.stop_signal) != 0)
            return o;
        r.particles = result.summary.at("particles").get<std::size_t>();
        r.results.tensile_strength = result.summary.at("tensile_strength_mpa").get<double>() * mpa;
    }
    r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return o;
}

// The jobs, at most `threads` at a time, each with its share of the threads; the
// outcomes in the order of the jobs. A run that throws ends the batch with its error.
std::vector<JobOutcome> run_batch(const std::vector<RunJob>& jobs, const RunOptions& run) {
    std::vector<JobOutcome> outcomes(jobs.size());
    const std::size_t at_once =
        std::max<std::size_t>(1, std::min(jobs.size(), static_cast<std::size_t>(run.threads)));
    RunOptions each = run;
    each.quiet = true; // the caller reports one line per run instead
    each.threads = std::max(1, run.threads / static_cast<int>(at_once));
    if (at_once == 1) {
        for (std::size_t k = 0; k < jobs.size(); ++k)
            outcomes[k] = execute(jobs[k], each);
        return outcomes;
    }
    std::vector<std::exception_ptr> errors(jobs.size());
    std::atomic<std::size_t> next{0};
    std::vector<std::thread> workers;
    for (std::size_t w = 0; w < at_once; ++w)
        workers.emplace_back([&] {
            for (std::size_t k; (k = next++) < jobs.size();) {
                try {
                    outcomes[k] = execute(jobs[k], each);
                } catch (...) {
                    errors[k] = std::current_exception();
                }
            }
        });
    for (std::thread& t : workers)
        t.join();
    for (const std::exception_ptr& e : errors)
        if (e)
            std::rethrow_exception(e);
    return outcomes;
}

// The largest misfit over the targets, an unreachable target's counted from the closest
// any complete point came to it.
std::size_t best_point(const MechanicsCalibration& c, const MechanicsTargets& targets) {
    std::array<double, 4> closest;
    closest.fill(std::numeric_limits<double>::infinity());
    for (const MechanicsPoint& p : c.points)
        if (complete(p.estimate)) {
            const auto e = misfits(p.estimate, targets);
            for (std::size_t k = 0; k < 4; ++k)
                closest[k] = std::min(closest[k], e[k]);
        }
    std::optional<std::size_t> best;
    double best_score = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < c.points.size(); ++i) {
        const MechanicsPoint& p = c.points[i];
        if (!complete(p.estimate))
            continue;
        const auto e = misfits(p.estimate, targets);
        double score = 0.0;
        for (std::size_t k = 0; k < 4; ++k)
            score = std::max(score, c.reachable[k] ? e[k] : e[k] - closest[k]);
        // Ties (and near ties) go to a point measured at full size, then to the later one.
        if (score < best_score || (score == best_score && p.ucs_at_full_size)) {
            best_score = score;
            best = i;
        }
    }
    return best ? *best : c.points.size() - 1; // no complete point: the last, partial one
}

std::string parameters_text(const MicroParameters& p) {
    return fmt::format("E_p {:.4g} GPa, alpha {:.4g}, sigma_c {:.4g} MPa, tau_c {:.4g} MPa",
                       p.young_modulus / gpa, p.stiffness_ratio, p.tensile_strength / mpa,
                       p.shear_strength / mpa);
}

nlohmann::ordered_json response_json(const MechanicsResponse& r) {
    nlohmann::ordered_json j;
    for (std::size_t k = 0; k < 4; ++k) {
        const auto v = response_value(r, k);
        j[mechanics_target_keys[k]] =
            v ? nlohmann::ordered_json(in_key_unit(k, *v)) : nlohmann::ordered_json(nullptr);
    }
    return j;
}

// A run's results: the UCS test's E, nu (with the window they were read in, and the
// case's own 10-50 % reading) and UCS, or the Brazilian test's sigma_t.
nlohmann::ordered_json run_results_json(const MechanicsRun& r) {
    nlohmann::ordered_json j;
    if (r.test == CalibrationTest::brazilian) {
        j["tensile_strength_mpa"] = *r.results.tensile_strength / mpa;
        return j;
    }
    j["young_modulus_gpa"] = *r.results.young_modulus / gpa;
    j["poisson_ratio"] = *r.results.poisson_ratio;
    j["ucs_mpa"] = *r.results.ucs / mpa;
    j["elastic_window"] = {r.elastic_window[0], r.elastic_window[1]};
    j["case_elastic_fit"] = nullptr;
    if (r.standard_fit)
        j["case_elastic_fit"] = {{"young_modulus_gpa", (*r.standard_fit)[0] / gpa},
                                 {"poisson_ratio", (*r.standard_fit)[1]}};
    return j;
}

// The four fitted keys with the values a case file holds for them.
nlohmann::ordered_json parameters_json(const CaseConfig& ucs, const MicroParameters& p) {
    const nlohmann::ordered_json entries = case_entries_json(with_parameters(ucs, p));
    nlohmann::ordered_json j;
    for (const char* key : parameter_keys)
        j[key] = entries.at(key);
    return j;
}

nlohmann::ordered_json specimen_json(const MechanicsRun& r) {
    nlohmann::ordered_json j;
    j["size"] = r.size == CalibrationSize::full ? "full" : "search";
    if (r.shape.outline == SpecimenShape::Outline::disc) {
        j["outline"] = "disc";
        j["diameter_mm"] = r.shape.diameter / mm;
    } else {
        j["outline"] = "rectangle";
        j["width_mm"] = r.shape.width / mm;
        j["height_mm"] = r.shape.height / mm;
    }
    j["particles"] = r.particles;
    return j;
}

} // namespace

void check_mechanics_calibration(const CaseConfig& ucs,
                                 const MechanicsCalibrationOptions& options) {
    std::vector<InputIssue> issues;
    if (ucs.scenario != ScenarioKind::ucs)
        issues.push_back({ucs.source_file, 0, "scenario",
                          fmt::format("got \"{}\", expected \"ucs\": calibrate mechanics runs the "
                                      "UCS test of the case and a Brazilian test derived from it",
                                      scenario_name(ucs.scenario))});
    else if (ucs.packing.shape.outline != SpecimenShape::Outline::rectangle)
        issues.push_back({ucs.source_file, 0, "specimen.outline",
                          "got \"disc\", expected \"rectangle\": the UCS specimen of the "
                          "calibration is a rectangle (its width is the Brazilian disc's "
                          "diameter)"});
    const auto positive = [&](const char* option, double value, const char* what) {
        if (!(std::isfinite(value) && value > 0.0))
            issues.push_back({option, 0, "",
                              fmt::format("got {}, expected a positive, finite {}", value, what)});
    };
    const MechanicsTargets& t = options.targets;
    positive("--target-young-modulus-gpa", t.young_modulus / gpa, "Young's modulus (GPa)");
    if (!(std::isfinite(t.poisson_ratio) && t.poisson_ratio > 0.0 && t.poisson_ratio < 1.0))
        issues.push_back({"--target-poisson-ratio", 0, "",
                          fmt::format("got {}, expected 0 < value < 1 (a 2D Poisson's ratio)",
                                      t.poisson_ratio)});
    positive("--target-ucs-mpa", t.ucs / mpa, "strength (MPa)");
    positive("--target-tensile-strength-mpa", t.tensile_strength / mpa, "strength (MPa)");
    if (!(options.tolerance > 0.0 && options.tolerance < 1.0))
        issues.push_back({"--tolerance", 0, "",
                          fmt::format("got {}, expected 0 < value < 1 (relative error of each "
                                      "property)",
                                      options.tolerance)});
    if (options.max_runs < 1)
        issues.push_back({"--max-runs", 0, "",
                          fmt::format("got {}, expected an integer >= 1", options.max_runs)});
    if (!(options.search_scale > 0.0 && options.search_scale <= 1.0))
        issues.push_back({"--search-scale", 0, "",
                          fmt::format("got {}, expected 0 < value <= 1 (the search specimen's "
                                      "size over the case's)",
                                      options.search_scale)});
    if (!(options.min_stiffness_ratio > 0.0 &&
          options.min_stiffness_ratio < options.max_stiffness_ratio &&
          std::isfinite(options.max_stiffness_ratio)))
        issues.push_back({"--stiffness-ratio-range", 0, "",
                          fmt::format("got [{}, {}], expected 0 < min < max",
                                      options.min_stiffness_ratio, options.max_stiffness_ratio)});
    if (!issues.empty())
        throw InputError(std::move(issues));
}

CaseConfig brazilian_case_of(const CaseConfig& ucs) {
    CaseConfig c = ucs;
    c.scenario = ScenarioKind::brazilian;
    c.packing.shape.outline = SpecimenShape::Outline::disc;
    c.packing.shape.diameter = ucs.packing.shape.width;
    c.title =
        fmt::format("Brazilian test of {} ({:g} mm disc)",
                    ucs.title.empty() ? ucs.source_file : ucs.title, c.packing.shape.diameter / mm);
    return c;
}

CaseConfig with_parameters(const CaseConfig& config, const MicroParameters& parameters) {
    CaseConfig c = config;
    c.rock.young_modulus = parameters.young_modulus;
    c.rock.stiffness_ratio = parameters.stiffness_ratio;
    c.rock.tensile_strength = parameters.tensile_strength;
    c.rock.shear_strength = parameters.shear_strength;
    return c;
}

MicroParameters parameters_of(const CaseConfig& config) {
    return {config.rock.young_modulus, config.rock.stiffness_ratio, config.rock.tensile_strength,
            config.rock.shear_strength};
}

MechanicsCalibration calibrate_mechanics(const CaseConfig& ucs,
                                         const MechanicsCalibrationOptions& options,
                                         const RunOptions& run,
                                         const std::function<void(const MechanicsRun&)>& on_run) {
    check_mechanics_calibration(ucs, options);
    const MechanicsTargets& targets = options.targets;
    const bool search = options.search_scale < 1.0;
    const CaseConfig search_ucs = search ? search_case_of(ucs, options.search_scale) : ucs;
    const CaseConfig brazilian = brazilian_case_of(ucs);
    const CalibrationSize ucs_size = search ? CalibrationSize::search : CalibrationSize::full;
    // A search point is confirmed at full size once within half the tolerance: room for
    // a size ratio that moves a little between the first point and this one.
    const double search_tolerance = search ? 0.5 * options.tolerance : options.tolerance;
    const double alpha_lo = options.min_stiffness_ratio, alpha_hi = options.max_stiffness_ratio;

    MechanicsCalibration out;
    const auto begin = std::chrono::steady_clock::now();
    // Runs the jobs that the run budget leaves room for, in order; the completed runs.
    const auto run_jobs = [&](std::vector<RunJob> jobs) {
        const auto room = static_cast<std::size_t>(options.max_runs) - out.runs.size();
        if (jobs.size() > room)
            jobs.resize(room);
        for (RunJob& job : jobs)
            job.reading = options.elastic_reading;
        std::vector<MechanicsRun> done;
        std::vector<JobOutcome> outcomes;
        try {
            outcomes = run_batch(jobs, run);
        } catch (const SimulationError& e) {
            // A run that cannot go on (its health check): the calibration stops there, with
            // what the runs before it gave.
            out.error = e.what();
            return done;
        }
        for (JobOutcome& o : outcomes) {
            if (o.stop_signal != 0) {
                out.stop_signal = o.stop_signal;
                continue;
            }
            out.runs.push_back(o.run);
            done.push_back(o.run);
            if (on_run)
                on_run(o.run);
        }
        return done;
    };
    const auto find = [](const std::vector<MechanicsRun>& runs, CalibrationTest test,
                         CalibrationSize size) -> std::optional<MechanicsRun> {
        for (const MechanicsRun& r : runs)
            if (r.test == test && r.size == size)
                return r;
        return std::nullopt;
    };
    const auto measure_size_ratios = [&](const MechanicsRun& full, const MechanicsRun& small) {
        out.size_ratios = {*full.results.young_modulus / *small.results.young_modulus,
                           *full.results.poisson_ratio / *small.results.poisson_ratio,
                           *full.results.ucs / *small.results.ucs};
    };
    const auto take_full_ucs = [](MechanicsPoint& point, const MechanicsRun& full) {
        point.estimate.young_modulus = full.results.young_modulus;
        point.estimate.poisson_ratio = full.results.poisson_ratio;
        point.estimate.ucs = full.results.ucs;
        point.ucs_at_full_size = true;
    };

    // The search-size UCS results of each complete point, for the updates (their targets
    // are the targets divided by the size ratios).
    struct SearchResult {
        MicroParameters parameters;
        double young_modulus, poisson_ratio, ucs;
    };
    std::vector<SearchResult> history;
    MicroParameters p = parameters_of(ucs);
    bool stalled = false;
    while (static_cast<int>(out.runs.size()) < options.max_runs && !stalled) {
        std::vector<RunJob> jobs;
        if (search && out.points.empty()) // the size ratios, at the case's own parameters
            jobs.push_back({CalibrationTest::ucs, CalibrationSize::full, with_parameters(ucs, p)});
        jobs.push_back({CalibrationTest::ucs, ucs_size, with_parameters(search_ucs, p)});
        jobs.push_back(
            {CalibrationTest::brazilian, CalibrationSize::full, with_parameters(brazilian, p)});
        const std::vector<MechanicsRun> done = run_jobs(std::move(jobs));
        if (out.stop_signal != 0 || !out.error.empty())
            break;

        MechanicsPoint point{p, {}, false};
        const auto small = find(done, CalibrationTest::ucs, ucs_size);
        const auto full = search ? find(done, CalibrationTest::ucs, CalibrationSize::full)
                                 : std::optional<MechanicsRun>{};
        const auto disc = find(done, CalibrationTest::brazilian, CalibrationSize::full);
        if (full && small)
            measure_size_ratios(*full, *small);
        if (full)
            take_full_ucs(point, *full);
        else if (small) {
            point.estimate.young_modulus = *small->results.young_modulus * out.size_ratios[0];
            point.estimate.poisson_ratio = *small->results.poisson_ratio * out.size_ratios[1];
            point.estimate.ucs = *small->results.ucs * out.size_ratios[2];
            point.ucs_at_full_size = !search;
        }
        if (disc)
            point.estimate.tensile_strength = disc->results.tensile_strength;
        if (!small || !disc) { // out of runs: a partial point, no update from it
            out.points.push_back(point);
            break;
        }
        history.push_back(
            {p, *small->results.young_modulus, *small->results.poisson_ratio, *small->results.ucs});
        if (poisson_ratio_unreachable(p.stiffness_ratio, *point.estimate.poisson_ratio,
                                      targets.poisson_ratio, options.tolerance, alpha_lo, alpha_hi))
            out.reachable[1] = false;

        if (!point.ucs_at_full_size &&
            reachable_within(point.estimate, targets, out.reachable, search_tolerance)) {
            // Within half the tolerance at the search size: the UCS test at full size.
            const auto confirm =
                run_jobs({{CalibrationTest::ucs, CalibrationSize::full, with_parameters(ucs, p)}});
            if (confirm.empty()) { // out of runs, interrupted or failed: as estimated
                out.points.push_back(point);
                break;
            }
            measure_size_ratios(confirm.front(), *small);
            take_full_ucs(point, confirm.front());
        }
        out.points.push_back(point);
        if (point.ucs_at_full_size &&
            reachable_within(point.estimate, targets, out.reachable, options.tolerance))
            break; // every reachable target met at full size

        // The updates, in the order of docs/calibration.md: alpha for nu, E_p for E at the
        // new alpha, sigma_c for sigma_t, tau_c for the UCS. A parameter whose target is
        // met (within the search tolerance) stays, so that the others' secants see points
        // that differ in their own parameter only.
        const auto& r = out.size_ratios;
        const MechanicsTargets search_targets = {targets.young_modulus / r[0],
                                                 targets.poisson_ratio / r[1], targets.ucs / r[2],
                                                 targets.tensile_strength};
        const SearchResult& now = history.back();
        const auto met = [&](double measured, double target) {
            return within_tolerance(measured, target, search_tolerance);
        };
        // The points that differ from this one only in `varied` (and E_p, which moves
        // neither nu nor the strengths), as (x, f) for a secant.
        const auto comparable = [&](double MicroParameters::*varied, double SearchResult::*f) {
            std::vector<ResponsePoint> points;
            for (const SearchResult& h : history) {
                MicroParameters a = h.parameters, b = p;
                a.*varied = b.*varied = 0.0;
                a.young_modulus = b.young_modulus = 0.0;
                if (a == b)
                    points.push_back({h.parameters.*varied, h.*f});
            }
            return points;
        };
        // Every point, whatever its other parameters: how often nu swung across its target.
        const auto all_points = [&](double MicroParameters::*x, double SearchResult::*f) {
            std::vector<ResponsePoint> points;
            for (const SearchResult& h : history)
                points.push_back({h.parameters.*x, h.*f});
            return points;
        };
        MicroParameters next = p;
        if (!out.reachable[1])
            next.stiffness_ratio = alpha_lo; // the closest to the target it can come
        else if (!met(now.poisson_ratio, search_targets.poisson_ratio))
            next.stiffness_ratio = round_significant(
                relaxed_step(
                    p.stiffness_ratio,
                    stiffness_ratio_step(
                        comparable(&MicroParameters::stiffness_ratio, &SearchResult::poisson_ratio),
                        search_targets.poisson_ratio, alpha_lo, alpha_hi),
                    all_points(&MicroParameters::stiffness_ratio, &SearchResult::poisson_ratio),
                    search_targets.poisson_ratio),
                parameter_digits);
        std::vector<ResponsePoint> modulus_ratios; // E / E_p against alpha, every point
        for (const SearchResult& h : history)
            modulus_ratios.push_back(
                {h.parameters.stiffness_ratio, h.young_modulus / h.parameters.young_modulus});
        if (next.stiffness_ratio != p.stiffness_ratio ||
            !met(now.young_modulus, search_targets.young_modulus))
            next.young_modulus =
                round_significant(particle_modulus_step(modulus_ratios, next.stiffness_ratio,
                                                        search_targets.young_modulus),
                                  parameter_digits);
        const double unbounded = std::numeric_limits<double>::max();
        if (!met(*disc->results.tensile_strength, targets.tensile_strength))
            next.tensile_strength = round_significant(
                limit_step(p.tensile_strength,
                           scaling_step(p.tensile_strength, *disc->results.tensile_strength,
                                        targets.tensile_strength),
                           2.0, 0.0, unbounded),
                parameter_digits);
        if (!met(now.ucs, search_targets.ucs))
            next.shear_strength = round_significant(
                limit_step(p.shear_strength,
                           rising_response_step(
                               comparable(&MicroParameters::shear_strength, &SearchResult::ucs),
                               search_targets.ucs),
                           2.0, 0.0, unbounded),
                parameter_digits);
        // A point already run gives the same results again (a seeded run is
        // deterministic): the iteration cannot get closer.
        for (const MechanicsPoint& done_point : out.points)
            stalled = stalled || done_point.parameters == next;
        p = next;
    }
    out.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    if (!out.points.empty()) {
        const MechanicsPoint& last = out.points.back();
        const bool all_reachable = std::all_of(out.reachable.begin(), out.reachable.end(),
                                               [](bool reachable) { return reachable; });
        out.converged = last.ucs_at_full_size && all_reachable &&
                        reachable_within(last.estimate, targets, out.reachable, options.tolerance);
        out.best = out.converged ? out.points.size() - 1 : best_point(out, targets);
        const auto e = misfits(out.points[*out.best].estimate, targets);
        for (std::size_t k = 0; k < 4; ++k)
            out.within_tolerance[k] = e[k] <= options.tolerance;
    }
    return out;
}

nlohmann::ordered_json mechanics_calibration_summary(const CaseConfig& ucs,
                                                     const MechanicsCalibration& calibration,
                                                     const MechanicsCalibrationOptions& options) {
    nlohmann::ordered_json s;
    MechanicsResponse targets;
    targets.young_modulus = options.targets.young_modulus;
    targets.poisson_ratio = options.targets.poisson_ratio;
    targets.ucs = options.targets.ucs;
    targets.tensile_strength = options.targets.tensile_strength;
    s["targets"] = response_json(targets);
    s["achieved"] = nullptr;
    s["parameters"] = nullptr;
    s["ucs_test_at_full_size"] = nullptr;
    if (calibration.best) {
        const MechanicsPoint& best = calibration.points[*calibration.best];
        s["achieved"] = response_json(best.estimate);
        s["parameters"] = parameters_json(ucs, best.parameters);
        s["ucs_test_at_full_size"] = best.ucs_at_full_size;
    }
    s["converged"] = calibration.converged;
    s["reachable"] = nlohmann::ordered_json::object();
    s["within_tolerance"] = nlohmann::ordered_json::object();
    for (std::size_t k = 0; k < 4; ++k) {
        s["reachable"][mechanics_target_keys[k]] = calibration.reachable[k];
        s["within_tolerance"][mechanics_target_keys[k]] = calibration.within_tolerance[k];
    }
    s["runs"] = nlohmann::ordered_json::array();
    for (const MechanicsRun& r : calibration.runs)
        s["runs"].push_back({{"test", r.test == CalibrationTest::ucs ? "ucs" : "brazilian"},
                             {"specimen", specimen_json(r)},
                             {"parameters", parameters_json(ucs, r.parameters)},
                             {"results", run_results_json(r)},
                             {"wall_time_s", r.wall_time}});
    s["tolerance"] = options.tolerance;
    s["max_runs"] = options.max_runs;
    s["search_scale"] = options.search_scale;
    s["stiffness_ratio_range"] = {options.min_stiffness_ratio, options.max_stiffness_ratio};
    s["elastic_reading"] =
        options.elastic_reading == ElasticReading::pre_crack ? "pre-crack" : "case";
    s["size_ratios"] = {{"young_modulus", calibration.size_ratios[0]},
                        {"poisson_ratio", calibration.size_ratios[1]},
                        {"ucs", calibration.size_ratios[2]}};
    s["interrupted"] = calibration.stop_signal != 0;
    s["error"] = calibration.error.empty() ? nlohmann::ordered_json(nullptr)
                                           : nlohmann::ordered_json(calibration.error);
    s["wall_time_s"] = calibration.wall_time;
    return s;
}

std::string fitted_rock_table(const CaseConfig& ucs, const MechanicsCalibration& calibration) {
    const MicroParameters p =
        calibration.best ? calibration.points[*calibration.best].parameters : parameters_of(ucs);
    return case_table_toml(with_parameters(ucs, p), "rock");
}

std::string describe_run(const MechanicsRun& run) {
    const std::string specimen =
        run.shape.outline == SpecimenShape::Outline::disc
            ? fmt::format("{:g} mm disc", run.shape.diameter / mm)
            : fmt::format("{:g} x {:g} mm", run.shape.width / mm, run.shape.height / mm);
    const MechanicsResponse& r = run.results;
    const std::string results =
        run.test == CalibrationTest::ucs
            ? fmt::format("E {:.4g} GPa, nu {:.4g}, UCS {:.4g} MPa", *r.young_modulus / gpa,
                          *r.poisson_ratio, *r.ucs / mpa)
            : fmt::format("sigma_t {:.4g} MPa", *r.tensile_strength / mpa);
    return fmt::format("{} {} ({}, {} particles): {} -> {}; {:.1f} s",
                       run.test == CalibrationTest::ucs ? "ucs" : "brazilian",
                       run.size == CalibrationSize::full ? "full" : "search", specimen,
                       run.particles, parameters_text(run.parameters), results, run.wall_time);
}

} // namespace hfdem
