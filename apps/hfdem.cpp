// The hfdem command line: parse, call, report. No physics here.
#include "core/constants.hpp"
#include "core/error.hpp"
#include "core/stop_signal.hpp"
#include "hfdem/version.hpp"
#include "io/atomic_file.hpp"
#include "io/case_config.hpp"
#include "io/checkpoint.hpp"
#include "io/output_directory.hpp"
#include "io/plot_runner.hpp"
#include "io/shell_quote.hpp"
#include "io/table_writers.hpp"
#include "packing/packing.hpp"
#include "scenarios/case_batch.hpp"
#include "scenarios/case_batch_mpi.hpp"
#include "scenarios/case_batch_slurm.hpp"
#include "scenarios/case_sweep.hpp"
#include "scenarios/mechanics_calibration.hpp"
#include "scenarios/permeability_calibration.hpp"
#include "scenarios/run_case.hpp"
#include "scenarios/run_scenario.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <fmt/format.h>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

namespace {

constexpr int exit_input_error = 2;
constexpr int exit_run_error = 3;
constexpr int exit_checkpoint_refused = 4;
// An interrupted run exits 128 + the signal (130 for SIGINT, 143 for SIGTERM), as a
// shell reports a process the signal ended.

// The figures at the end of a run: the report is written already, so a failure here is
// a warning and changes neither the report nor the exit code.
void make_run_figures(const std::string& out_dir, const hfdem::PlotOptions& options) {
    try {
        hfdem::make_figures(out_dir, options);
    } catch (const std::exception& e) {
        std::cerr << "hfdem: warning: figures not made: " << e.what() << "; the report in "
                  << out_dir << " is complete (retry with: hfdem plot " << out_dir << ")\n";
    }
}

std::vector<hfdem::CaseOverride> case_overrides(const std::vector<std::string>& assignments) {
    std::vector<hfdem::CaseOverride> overrides;
    for (const std::string& a : assignments)
        overrides.push_back(hfdem::parse_case_override(a));
    return overrides;
}

// " --set 'a=1' --set 'b=2'": the overrides as a shell would take them back.
std::string set_arguments(const std::vector<std::string>& sets) {
    std::string out;
    for (const std::string& s : sets)
        out += " --set " + hfdem::shell_quoted(s);
    return out;
}

// How the snapshots' .vtp files hold their numbers (--ascii-vtk).
hfdem::VtkEncoding vtk_encoding(bool ascii) {
    return ascii ? hfdem::VtkEncoding::ascii : hfdem::VtkEncoding::binary;
}

int command_run(const std::string& case_file, const std::vector<std::string>& sets,
                const std::string& out_dir, int threads, bool quiet, bool overwrite, bool resume,
                bool plots, const hfdem::PlotOptions& plot_options, bool ascii_vtk) {
    const hfdem::CaseConfig config = hfdem::load_case_file(case_file, case_overrides(sets));
    hfdem::CaseRunRequest request;
    request.out_dir = out_dir;
    request.threads = threads;
    request.quiet = quiet;
    request.mode = hfdem::output_mode(resume, overwrite);
    request.case_label = case_file;
    request.vtk_encoding = vtk_encoding(ascii_vtk);
    const hfdem::ScenarioResult result = hfdem::run_case_into_directory(config, request);
    if (result.stop_signal != 0) {
        const std::string reason = result.summary["stop_reason"].get<std::string>();
        std::cerr << fmt::format("hfdem: {}: wrote the checkpoint {} and a partial report to {}; "
                                 "continue with: hfdem run {}{} --out {} --resume{}\n",
                                 reason, (request.out_dir / hfdem::checkpoint_file_name).string(),
                                 out_dir, case_file, set_arguments(sets), out_dir,
                                 ascii_vtk ? " --ascii-vtk" : "");
        return 128 + result.stop_signal;
    }
    if (!quiet)
        std::cerr << "wrote " << out_dir << "/summary.json\n";
    if (plots)
        make_run_figures(out_dir, plot_options);
    std::cout << result.summary.dump(2) << "\n";
    return 0;
}

int command_plot(const std::string& run_dir, const hfdem::PlotOptions& options) {
    hfdem::make_figures(run_dir, options);
    return 0;
}

// Checks a --format list as the command line is parsed: a bad value stops `hfdem run`
// before the run, not after it.
const CLI::Validator plot_format_list(
    [](std::string& list) {
        try {
            hfdem::parse_plot_formats(list);
        } catch (const hfdem::PlotError& e) {
            return std::string(e.what());
        }
        return std::string();
    },
    "", "figure formats");

int command_check(const std::string& case_file, const std::vector<std::string>& sets) {
    const hfdem::CaseConfig config = hfdem::load_case_file(case_file, case_overrides(sets));
    hfdem::validate_case_with_specimen(config);
    std::cout << case_file << ": valid " << hfdem::scenario_name(config.scenario) << " case\n";
    return 0;
}

int command_pack(const std::string& case_file, const std::string& out_dir, bool overwrite) {
    const hfdem::CaseConfig config = hfdem::load_case_file(case_file);
    hfdem::prepare_output_directory(out_dir, hfdem::output_mode(false, overwrite));
    const auto start = std::chrono::steady_clock::now();
    const hfdem::Packing packing = hfdem::pack_specimen(config.packing);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    hfdem::Particles particles;
    for (std::size_t k = 0; k < packing.radii.size(); ++k)
        particles.add(packing.centres[k], packing.radii[k], config.rock.density,
                      config.rock.thickness);
    std::vector<double> radii = packing.radii;
    std::sort(radii.begin(), radii.end());
    auto quantile = [&](double q) {
        return radii[static_cast<std::size_t>(q * static_cast<double>(radii.size() - 1))] /
               hfdem::mm;
    };
    double mean_r2 = 0.0;
    for (double r : radii)
        mean_r2 += r * r;
    mean_r2 /= static_cast<double>(radii.size());
    nlohmann::ordered_json summary;
    summary["case_file"] = case_file;
    summary["particles"] = packing.radii.size();
    summary["porosity"] = packing.porosity;
    summary["borehole_ring_radius_mm"] = packing.borehole_ring_radius / hfdem::mm;
    summary["mean_radius_squared_mm2"] = mean_r2 / (hfdem::mm * hfdem::mm);
    summary["radius_quantiles_mm"] = {{"min", quantile(0.0)},
                                      {"q25", quantile(0.25)},
                                      {"median", quantile(0.5)},
                                      {"q75", quantile(0.75)},
                                      {"max", quantile(1.0)}};
    summary["packing_wall_time_s"] = seconds;
    hfdem::write_file_atomically(std::filesystem::path(out_dir) / "particles.csv",
                                 hfdem::particles_csv(particles));
    hfdem::write_file_atomically(std::filesystem::path(out_dir) / "summary.json",
                                 summary.dump(2) + "\n");
    std::cout << summary.dump(2) << "\n";
    return 0;
}

// What a calibration does before its first run: the case checked with its specimen
// (before anything is written), the output folder prepared, the stop signals caught,
// and the options of every run.
hfdem::RunOptions calibration_run_options(const hfdem::CaseConfig& config,
                                          const std::string& out_dir, int threads, bool overwrite) {
    hfdem::validate_case_with_specimen(config);
    if (!out_dir.empty())
        hfdem::prepare_output_directory(out_dir, hfdem::output_mode(false, overwrite));
    hfdem::install_stop_signal_handlers();
    hfdem::RunOptions options;
    options.threads = threads;
    options.stop_signal = hfdem::requested_stop_signal;
    return options;
}

// DIR/calibration.json, atomically, with the case file it calibrated.
void write_calibration_json(const std::string& out_dir, nlohmann::ordered_json summary,
                            const std::string& case_file, bool quiet) {
    summary["case_file"] = case_file;
    hfdem::write_file_atomically(std::filesystem::path(out_dir) / "calibration.json",
                                 summary.dump(2) + "\n");
    if (!quiet)
        std::cerr << "wrote " << out_dir << "/calibration.json\n";
}

// The exit of a calibration that a stop signal ended after `completed` runs.
int stopped_calibration(const char* kind, int stop_signal, std::size_t completed) {
    std::cerr << fmt::format("hfdem: calibrate {}: {} after {} completed runs\n", kind,
                             hfdem::stop_signal_name(stop_signal), completed);
    return 128 + stop_signal;
}

int command_calibrate_permeability(const std::string& case_file, const std::string& out_dir,
                                   const hfdem::PermeabilityCalibrationOptions& calibration,
                                   int threads, bool quiet, bool overwrite, bool ascii_vtk) {
    const hfdem::CaseConfig config = hfdem::load_case_file(case_file);
    hfdem::check_permeability_calibration(config, calibration);
    hfdem::RunOptions options = calibration_run_options(config, out_dir, threads, overwrite);
    options.output_dir = out_dir; // each trial's snapshots; the last trial's stay
    options.vtk_encoding = vtk_encoding(ascii_vtk);
    int count = 0;
    const auto progress = [&](const hfdem::CalibrationIteration& step) {
        if (!quiet)
            std::cerr << fmt::format("[calibrate] {}/{}: w0 = {:.6g} m, k = {:.6g} m^2, k/target "
                                     "= {:.5f}, {:.1f} s\n",
                                     ++count, calibration.max_iterations, step.zero_load_aperture,
                                     step.permeability, step.permeability / calibration.target,
                                     step.wall_time);
    };
    hfdem::PermeabilityCalibration result =
        hfdem::calibrate_permeability(config, calibration, options, progress);
    if (!out_dir.empty()) {
        result.last_run.summary["case_file"] = case_file;
        hfdem::write_scenario_result(out_dir, result.last_run);
        write_calibration_json(out_dir, hfdem::calibration_summary(result, calibration), case_file,
                               quiet);
    }
    if (result.stop_signal != 0)
        return stopped_calibration("permeability", result.stop_signal, result.iterations.size());
    const hfdem::CalibrationIteration& last = result.iterations.back();
    if (!result.converged) {
        std::cerr << fmt::format(
            "hfdem: calibrate permeability: {}: not converged in {} runs: k = {:.6g} m^2 at w0 = "
            "{:.6g} m is {:+.3g} % off the target {:.6g} m^2 (tolerance {:.3g} %); the next "
            "estimate would be w0 = {:.6g} m (raise --max-iterations or --tolerance)\n",
            case_file, result.iterations.size(), last.permeability, last.zero_load_aperture,
            100.0 * (last.permeability / calibration.target - 1.0), calibration.target,
            100.0 * calibration.tolerance, *result.next_zero_load_aperture);
        return exit_run_error;
    }
    std::cout << fmt::format("w0_m = {:.6g}\n", last.zero_load_aperture);
    return 0;
}

// The --target-* options of `calibrate mechanics`, in the units their names carry.
struct MechanicsTargetArguments {
    double young_modulus_gpa = 0.0;
    double poisson_ratio = 0.0;
    double ucs_mpa = 0.0;
    double tensile_strength_mpa = 0.0;
};

int command_calibrate_mechanics(const std::string& case_file, const std::string& out_dir,
                                const MechanicsTargetArguments& targets,
                                hfdem::MechanicsCalibrationOptions calibration, int threads,
                                bool quiet, bool overwrite) {
    calibration.targets = {targets.young_modulus_gpa * hfdem::gpa, targets.poisson_ratio,
                           targets.ucs_mpa * hfdem::mpa, targets.tensile_strength_mpa * hfdem::mpa};
    const hfdem::CaseConfig config = hfdem::load_case_file(case_file);
    hfdem::check_mechanics_calibration(config, calibration);
    const hfdem::RunOptions options = calibration_run_options(config, out_dir, threads, overwrite);
    int count = 0;
    const auto progress = [&](const hfdem::MechanicsRun& run) {
        if (!quiet)
            std::cerr << fmt::format("[calibrate] {}/{}: {}\n", ++count, calibration.max_runs,
                                     hfdem::describe_run(run));
    };
    const hfdem::MechanicsCalibration result =
        hfdem::calibrate_mechanics(config, calibration, options, progress);
    if (!out_dir.empty()) {
        write_calibration_json(out_dir,
                               hfdem::mechanics_calibration_summary(config, result, calibration),
                               case_file, quiet);
    }
    if (result.stop_signal != 0)
        return stopped_calibration("mechanics", result.stop_signal, result.runs.size());
    std::cout << hfdem::fitted_rock_table(config, result);
    if (!result.error.empty()) {
        std::cerr << fmt::format("hfdem: calibrate mechanics: {}: a run failed after {} "
                                 "completed runs: {}; the [rock] table on stdout is the best "
                                 "point found before it\n",
                                 case_file, result.runs.size(), result.error);
        return exit_run_error;
    }
    if (!result.converged) {
        std::string missed;
        for (std::size_t k = 0; k < 4; ++k)
            if (!result.within_tolerance[k])
                missed += fmt::format("{}{}{}", missed.empty() ? "" : ", ",
                                      hfdem::mechanics_target_keys[k],
                                      result.reachable[k] ? "" : " (unreachable)");
        std::cerr << fmt::format(
            "hfdem: calibrate mechanics: {}: not converged in {} runs (tolerance {:.3g} %){}{}; "
            "the [rock] table on stdout is the best point found\n",
            case_file, result.runs.size(), 100.0 * calibration.tolerance,
            missed.empty() ? "" : ": off target: ", missed);
        return exit_run_error;
    }
    return 0;
}

struct CasesArguments {
    std::string out_dir;
    std::string only;
    std::string cases_dir = "examples/reference";
    int jobs = 1;
    int threads = 0; // 0: 1 when jobs > 1, else the hardware threads
    bool table_only = false;
    bool quiet = false;
    bool mpi = false;        // over the ranks of an MPI job (mpirun -n K hfdem cases --mpi)
    std::string slurm_array; // write this Slurm job-array script instead of running
    bool ascii_vtk = false;
};

// OUT/comparison.md and comparison.csv over `cases`, the table on stdout.
void write_table(const std::filesystem::path& out, const std::vector<hfdem::BatchCase>& cases,
                 bool quiet) {
    hfdem::write_comparison(out, cases);
    if (!quiet)
        std::cerr << "wrote " << (out / "comparison.md").string() << " and comparison.csv\n";
    std::ifstream table(out / "comparison.md");
    std::cout << table.rdbuf();
}

// How the batch runs: here, `jobs` child processes at a time, or over the ranks of an
// MPI job (one case per rank at a time).
enum class BatchPlace { here, mpi_ranks };

// Runs the cases not yet finished as a batch into `out` and writes its comparison table
// over `names` (hfdem cases, hfdem sweep); the exit code. Over MPI ranks, rank 0 writes
// the table and reports; the other ranks exit 0.
int run_batch_with_table(const std::vector<hfdem::BatchCase>& cases,
                         const std::filesystem::path& out, int jobs, int threads, bool quiet,
                         bool ascii_vtk, BatchPlace place = BatchPlace::here) {
    hfdem::install_stop_signal_handlers();
    hfdem::BatchOptions options;
    options.program = std::filesystem::read_symlink("/proc/self/exe");
    options.out_dir = out;
    options.jobs = jobs;
    options.quiet = quiet;
    options.ascii_vtk = ascii_vtk;
    options.stop_signal = hfdem::requested_stop_signal;
    hfdem::BatchOutcome outcome;
    if (place == BatchPlace::mpi_ranks) {
        options.threads = threads; // 0: each rank's share of its node (case_batch_mpi.hpp)
        const hfdem::MpiBatchOutcome mpi = hfdem::run_case_batch_mpi(cases, options);
        if (!mpi.is_rank_zero)
            return 0;
        outcome = mpi.outcome;
    } else {
        options.threads = threads > 0 ? threads
                          : jobs > 1
                              ? 1
                              : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
        outcome = hfdem::run_case_batch(cases, options);
    }
    write_table(out, cases, quiet);
    if (outcome.stop_signal != 0)
        return 128 + outcome.stop_signal;
    return outcome.failed > 0 ? exit_run_error : 0;
}

// Writes the job-array script of the selected cases and says how to submit it.
int write_slurm_array(const CasesArguments& a, const std::vector<hfdem::BatchCase>& cases) {
    hfdem::SlurmArrayRequest request;
    request.script = a.slurm_array;
    request.program = std::filesystem::read_symlink("/proc/self/exe");
    request.out_dir = a.out_dir;
    request.cases_dir = a.cases_dir;
    request.cases = cases;
    request.threads = a.threads > 0 ? a.threads : 1;
    request.quiet = a.quiet;
    request.ascii_vtk = a.ascii_vtk;
    const auto ordered = hfdem::write_slurm_array_script(request);
    std::cerr << fmt::format("wrote {}: a Slurm job array of {} case(s), {} first; submit it "
                             "with: sbatch {}\n",
                             a.slurm_array, ordered.size(), ordered.front().name,
                             hfdem::shell_quoted(a.slurm_array));
    return 0;
}

int command_cases(const CasesArguments& a) {
    const std::filesystem::path out = a.out_dir;
    if (!a.table_only) {
        const auto cases =
            hfdem::select_cases(hfdem::list_cases(a.cases_dir), hfdem::split_case_names(a.only));
        if (!a.slurm_array.empty())
            return write_slurm_array(a, cases);
        return run_batch_with_table(cases, out, a.jobs, a.threads, a.quiet, a.ascii_vtk,
                                    a.mpi ? BatchPlace::mpi_ranks : BatchPlace::here);
    }
    std::vector<hfdem::BatchCase> found;
    for (const std::string& name : hfdem::cases_in_output(out))
        found.push_back({name, {}});
    if (found.empty())
        throw hfdem::BatchError(out.string() + " holds no case results to tabulate");
    write_table(out, hfdem::select_cases(found, hfdem::split_case_names(a.only)), a.quiet);
    return 0;
}

struct SweepArguments {
    std::string case_file;
    std::vector<std::string> vary; // KEY=V1,V2,...
    bool one_at_a_time = false;
    std::string out_dir;
    int jobs = 1;
    int threads = 0;
    bool quiet = false;
    bool ascii_vtk = false;
    bool mpi = false; // over the ranks of an MPI job, as hfdem cases --mpi
};

int command_sweep(const SweepArguments& a) {
    std::vector<hfdem::SweepFactor> factors;
    for (const std::string& v : a.vary)
        factors.push_back(hfdem::parse_sweep_factor(v));
    const std::filesystem::path base = a.case_file;
    const auto cases = hfdem::sweep_cases(base.stem().string(), factors,
                                          a.one_at_a_time ? hfdem::SweepDesign::one_at_a_time
                                                          : hfdem::SweepDesign::factorial);
    const std::filesystem::path out = a.out_dir;
    // Under --mpi every rank writes the same case files (atomically, the same bytes)
    // before the batch starts, so a rank never runs a case whose file it has not seen.
    const auto batch = hfdem::write_sweep_cases(base, cases, out / "cases");
    if (!a.quiet && !a.mpi) // over MPI the ranks' batch lines say it, once
        std::cerr << fmt::format("hfdem sweep: {} cases in {}\n", batch.size(),
                                 (out / "cases").string());
    return run_batch_with_table(batch, out, a.jobs, a.threads, a.quiet, a.ascii_vtk,
                                a.mpi ? BatchPlace::mpi_ranks : BatchPlace::here);
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"hfdem: flow-coupled distinct element simulation of hydraulic fracturing"};
    app.set_version_flag("--version", std::string("hfdem ") + hfdem::version_string);
    app.require_subcommand(1);

    std::string case_file, out_dir;
    std::vector<std::string> sets; // --set KEY=VALUE
    int threads = 1;
    bool quiet = false, overwrite = false, resume = false, no_plots = false, ascii_vtk = false;
    std::string plot_format_text = hfdem::default_plot_format;
    bool no_titles = false;
    const std::string format_help = "comma-separated: png, pdf, svg (e.g. pdf,png)";
    const std::string no_titles_help = "figures without titles (for a paper's own captions)";
    const std::string ascii_vtk_help =
        "write the ParaView snapshots (snapshots/*.vtp) as text instead of zlib-compressed "
        "binary (docs/paraview.md); the results are the same";

    auto* run = app.add_subcommand("run", "run the scenario of a case file");
    run->add_option("case", case_file, "case file (TOML)")->required();
    run->add_option("--out", out_dir, "output directory")->required();
    run->add_option("--set", sets,
                    "KEY=VALUE over the case file's value (repeatable; e.g. "
                    "--set injection.pressurizing_rate_mpa_s=100); the run's case.toml holds "
                    "the resolved case")
        ->allow_extra_args(false)
        ->take_all();
    run->add_option("--threads", threads, "OpenMP threads")->check(CLI::Range(1, 1024));
    run->add_flag("--quiet", quiet, "no progress lines on stderr");
    auto* run_overwrite =
        run->add_flag("--overwrite", overwrite, "allow writing into a non-empty directory");
    run->add_flag("--resume", resume,
                  "continue the run whose checkpoint (checkpoint.bin) the --out directory holds")
        ->excludes(run_overwrite);
    auto* run_no_plots = run->add_flag("--no-plots", no_plots,
                                       "do not make the figures (docs/figures.md) at the end");
    run->add_option("--plot-format", plot_format_text,
                    "formats of the figures at the end, " + format_help)
        ->check(plot_format_list)
        ->excludes(run_no_plots)
        ->capture_default_str();
    run->add_flag("--plot-no-titles", no_titles, no_titles_help)->excludes(run_no_plots);
    run->add_flag("--ascii-vtk", ascii_vtk, ascii_vtk_help);

    auto* plot = app.add_subcommand("plot", "make the figures of a finished run in DIR/figures");
    plot->add_option("dir", out_dir, "the run's output directory")
        ->required()
        ->check(CLI::ExistingDirectory);
    plot->add_flag("--quiet", quiet, "no progress lines on stderr (errors still)");
    plot->add_option("--format", plot_format_text, "figure formats, " + format_help)
        ->check(plot_format_list)
        ->capture_default_str();
    plot->add_flag("--no-titles", no_titles, no_titles_help);

    auto* check = app.add_subcommand("check", "validate a case file, run nothing");
    check->add_option("case", case_file, "case file (TOML)")->required();
    check->add_option("--set", sets, "KEY=VALUE over the case file's value (repeatable)")
        ->allow_extra_args(false)
        ->take_all();

    auto* pack = app.add_subcommand("pack", "make and save the specimen only");
    pack->add_option("case", case_file, "case file (TOML)")->required();
    pack->add_option("--out", out_dir, "output directory")->required();
    pack->add_flag("--overwrite", overwrite, "allow writing into a non-empty directory");

    auto* calibrate = app.add_subcommand("calibrate", "calibrate a micro-parameter of a case");
    calibrate->require_subcommand(1);
    hfdem::PermeabilityCalibrationOptions calibration;
    auto* calibrate_permeability = calibrate->add_subcommand(
        "permeability", "find the zero-load aperture w0 (fluid.zero_load_aperture_m) that gives "
                        "a target permeability in the case's permeability test");
    calibrate_permeability->add_option("case", case_file, "case file (TOML), scenario permeability")
        ->required();
    calibrate_permeability
        ->add_option("--target-m2", calibration.target, "target permeability, m^2")
        ->required();
    calibrate_permeability->add_option(
        "--out", out_dir, "output directory: calibration.json and the final run's report");
    calibrate_permeability->add_flag("--overwrite", overwrite,
                                     "allow writing into a non-empty directory");
    calibrate_permeability
        ->add_option("--tolerance", calibration.tolerance,
                     "converged when |k / target - 1| <= this")
        ->capture_default_str();
    calibrate_permeability
        ->add_option("--max-iterations", calibration.max_iterations,
                     "runs of the permeability test at most")
        ->capture_default_str();
    calibrate_permeability->add_option("--threads", threads, "OpenMP threads")
        ->check(CLI::Range(1, 1024));
    calibrate_permeability->add_flag("--quiet", quiet, "no progress lines on stderr");
    calibrate_permeability->add_flag("--ascii-vtk", ascii_vtk, ascii_vtk_help);

    MechanicsTargetArguments mechanics_targets;
    hfdem::MechanicsCalibrationOptions mechanics;
    std::vector<double> stiffness_ratio_range;
    auto* calibrate_mechanics = calibrate->add_subcommand(
        "mechanics",
        "find the particle modulus, stiffness ratio and bond strengths (rock.young_modulus_gpa, "
        "rock.stiffness_ratio, rock.tensile_strength_mpa, rock.shear_strength_mpa) for which "
        "the case's UCS test and its Brazilian test give target E, nu, UCS and tensile "
        "strength (docs/calibration.md)");
    calibrate_mechanics->add_option("case", case_file, "case file (TOML), scenario ucs")
        ->required();
    // Required, but checked after parsing (with the other input errors, exit code 2).
    const std::array<CLI::Option*, 4> target_options = {
        calibrate_mechanics->add_option("--target-young-modulus-gpa",
                                        mechanics_targets.young_modulus_gpa,
                                        "target Young's modulus of the UCS test, GPa"),
        calibrate_mechanics->add_option("--target-poisson-ratio", mechanics_targets.poisson_ratio,
                                        "target Poisson's ratio of the UCS test"),
        calibrate_mechanics->add_option("--target-ucs-mpa", mechanics_targets.ucs_mpa,
                                        "target UCS, MPa"),
        calibrate_mechanics->add_option("--target-tensile-strength-mpa",
                                        mechanics_targets.tensile_strength_mpa,
                                        "target tensile strength of the Brazilian test, MPa")};
    calibrate_mechanics->add_option("--out", out_dir, "output directory: calibration.json");
    calibrate_mechanics->add_flag("--overwrite", overwrite,
                                  "allow writing into a non-empty directory");
    calibrate_mechanics
        ->add_option("--tolerance", mechanics.tolerance,
                     "converged when every |measured / target - 1| <= this")
        ->capture_default_str();
    calibrate_mechanics
        ->add_option("--max-runs", mechanics.max_runs,
                     "runs of a test (UCS or Brazilian, any size) at most")
        ->capture_default_str();
    calibrate_mechanics
        ->add_option("--search-scale", mechanics.search_scale,
                     "the UCS specimen of the search: the case's width and height x this (1: "
                     "search at full size); results are confirmed at full size")
        ->capture_default_str();
    calibrate_mechanics
        ->add_option("--stiffness-ratio-range", stiffness_ratio_range,
                     "MIN MAX: the interval the stiffness ratio k_s / k_n is searched in "
                     "(default 0.02 2)")
        ->expected(2);
    std::string elastic_reading = "pre-crack";
    calibrate_mechanics
        ->add_option("--elastic-reading", elastic_reading,
                     "where the UCS test's E and nu are read: pre-crack (the case's elastic "
                     "window ended at the first bond failure) or case (the case's window, "
                     "as hfdem run reports them)")
        ->check(CLI::IsMember({"pre-crack", "case"}))
        ->capture_default_str();
    calibrate_mechanics
        ->add_option("--threads", threads,
                     "OpenMP threads; with 2 or more the tests of a parameter point run at "
                     "the same time")
        ->check(CLI::Range(1, 1024));
    calibrate_mechanics->add_flag("--quiet", quiet, "no progress lines on stderr");

    CasesArguments cases_args;
    auto* cases = app.add_subcommand(
        "cases", "run a batch of cases (default: the 12 reference cases) as child runs into "
                 "OUT/<case>/, skipping finished ones, and tabulate them in OUT/comparison.md "
                 "and OUT/comparison.csv");
    cases->add_option("--out", cases_args.out_dir, "output directory of the batch")->required();
    cases->add_option("--only", cases_args.only, "comma-separated case names (default: all)");
    auto* cases_jobs = cases->add_option("--jobs", cases_args.jobs, "cases run at a time")
                           ->check(CLI::Range(1, 1024))
                           ->capture_default_str();
    cases
        ->add_option("--threads", cases_args.threads,
                     "OpenMP threads of each case (default: 1 when --jobs > 1, else all)")
        ->check(CLI::Range(1, 1024));
    cases->add_option("--cases-dir", cases_args.cases_dir, "folder of the case files (*.toml)")
        ->capture_default_str();
    auto* cases_table_only =
        cases->add_flag("--table-only", cases_args.table_only,
                        "run nothing: rebuild the table from the runs in --out");
    auto* cases_mpi =
        cases
            ->add_flag("--mpi", cases_args.mpi,
                       "run the batch over the ranks of an MPI job, one case per rank at a time, "
                       "longest expected first (mpirun -n K hfdem cases --mpi ...; "
                       "docs/long-runs.md); --threads default: each rank's share of its node")
            ->excludes(cases_jobs)
            ->excludes(cases_table_only);
    cases
        ->add_option("--slurm-array", cases_args.slurm_array,
                     "run nothing: write a Slurm job-array script (e.g. DIR/job.sh) with one "
                     "task per selected case, to submit with sbatch (docs/long-runs.md); "
                     "--threads: its --cpus-per-task (default 1)")
        ->excludes(cases_jobs)
        ->excludes(cases_table_only)
        ->excludes(cases_mpi);
    cases->add_flag("--quiet", cases_args.quiet, "no progress lines on stderr (passed on)");
    cases->add_flag("--ascii-vtk", cases_args.ascii_vtk, ascii_vtk_help + " (passed on)");

    SweepArguments sweep_args;
    auto* sweep = app.add_subcommand(
        "sweep", "run a parameter study of one case: every combination of the --vary values (or "
                 "one factor at a time) as a batch into OUT/<case>/, its case files in OUT/cases, "
                 "tabulated in OUT/comparison.md and comparison.csv");
    sweep->add_option("case", sweep_args.case_file, "the base case file (TOML)")->required();
    sweep
        ->add_option("--vary", sweep_args.vary,
                     "KEY=V1,V2,... a key and its values (repeatable), e.g. "
                     "--vary fluid.viscosity_pa_s=1e-4,0.1")
        ->required()
        ->allow_extra_args(false)
        ->take_all();
    sweep->add_flag("--one-at-a-time", sweep_args.one_at_a_time,
                    "the base case and each value of each key alone, instead of every combination");
    sweep->add_option("--out", sweep_args.out_dir, "output directory of the study")->required();
    auto* sweep_jobs = sweep->add_option("--jobs", sweep_args.jobs, "cases run at a time")
                           ->check(CLI::Range(1, 1024));
    sweep
        ->add_flag("--mpi", sweep_args.mpi,
                   "run the study over the ranks of an MPI job, as hfdem cases --mpi "
                   "(mpirun -n K hfdem sweep ... --mpi; docs/long-runs.md)")
        ->excludes(sweep_jobs);
    sweep
        ->add_option("--threads", sweep_args.threads,
                     "OpenMP threads of each case (default: 1 when --jobs > 1, else all)")
        ->check(CLI::Range(1, 1024));
    sweep->add_flag("--quiet", sweep_args.quiet, "no progress lines on stderr (passed on)");
    sweep->add_flag("--ascii-vtk", sweep_args.ascii_vtk, ascii_vtk_help + " (passed on)");

    CLI11_PARSE(app, argc, argv);
    try {
        hfdem::PlotOptions plot_options;
        plot_options.quiet = quiet;
        plot_options.formats = hfdem::parse_plot_formats(plot_format_text);
        plot_options.titles = !no_titles;
        if (run->parsed())
            return command_run(case_file, sets, out_dir, threads, quiet, overwrite, resume,
                               !no_plots, plot_options, ascii_vtk);
        if (plot->parsed())
            return command_plot(out_dir, plot_options);
        if (check->parsed())
            return command_check(case_file, sets);
        if (pack->parsed())
            return command_pack(case_file, out_dir, overwrite);
        if (calibrate_permeability->parsed())
            return command_calibrate_permeability(case_file, out_dir, calibration, threads, quiet,
                                                  overwrite, ascii_vtk);
        if (calibrate_mechanics->parsed()) {
            std::vector<hfdem::InputIssue> missing;
            for (const CLI::Option* option : target_options)
                if (option->count() == 0)
                    missing.push_back({option->get_name(), 0, "",
                                       "missing: expected the " + option->get_description() +
                                           "; calibrate mechanics needs all four --target-* "
                                           "options"});
            if (!missing.empty())
                throw hfdem::InputError(std::move(missing));
            if (!stiffness_ratio_range.empty()) {
                mechanics.min_stiffness_ratio = stiffness_ratio_range[0];
                mechanics.max_stiffness_ratio = stiffness_ratio_range[1];
            }
            mechanics.elastic_reading = elastic_reading == "case"
                                            ? hfdem::ElasticReading::case_window
                                            : hfdem::ElasticReading::pre_crack;
            return command_calibrate_mechanics(case_file, out_dir, mechanics_targets, mechanics,
                                               threads, quiet, overwrite);
        }
        if (cases->parsed())
            return command_cases(cases_args);
        if (sweep->parsed())
            return command_sweep(sweep_args);
    } catch (const hfdem::BatchError& e) {
        std::cerr << "hfdem: " << (sweep->parsed() ? "sweep" : "cases") << ": " << e.what() << "\n";
        return exit_input_error;
    } catch (const hfdem::InputError& e) {
        std::cerr << e.what();
        return exit_input_error;
    } catch (const hfdem::CheckpointError& e) {
        std::cerr << "hfdem: " << e.what() << "\n";
        return exit_checkpoint_refused;
    } catch (const hfdem::SimulationError& e) {
        std::cerr << "hfdem: run stopped: " << e.what() << "\n";
        const auto checkpoint = std::filesystem::path(out_dir) / hfdem::checkpoint_file_name;
        if (run->parsed() && std::filesystem::exists(checkpoint))
            std::cerr << "hfdem: the last good checkpoint, written before the problem, is "
                      << checkpoint.string() << "\n";
        return exit_run_error;
    } catch (const std::exception& e) {
        std::cerr << "hfdem: " << e.what() << "\n";
        return exit_run_error;
    }
    return 0;
}
