// The hfdem command line: parse, call, report. No physics here.
#include "core/constants.hpp"
#include "core/error.hpp"
#include "core/stop_signal.hpp"
#include "hfdem/version.hpp"
#include "io/atomic_file.hpp"
#include "io/case_config.hpp"
#include "io/checkpoint.hpp"
#include "io/output_directory.hpp"
#include "io/table_writers.hpp"
#include "packing/packing.hpp"
#include "scenarios/run_scenario.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <fmt/format.h>
#include <iostream>
#include <nlohmann/json.hpp>

namespace {

constexpr int exit_input_error = 2;
constexpr int exit_run_error = 3;
constexpr int exit_checkpoint_refused = 4;
// An interrupted run exits 128 + the signal (130 for SIGINT, 143 for SIGTERM), as a
// shell reports a process the signal ended.

int command_run(const std::string& case_file, const std::string& out_dir, int threads, bool quiet,
                bool overwrite, bool resume) {
    const hfdem::CaseConfig config = hfdem::load_case_file(case_file);
    hfdem::validate_case_with_specimen(config); // before anything is written
    hfdem::prepare_output_directory(out_dir, resume      ? hfdem::OutputMode::resume
                                             : overwrite ? hfdem::OutputMode::overwrite
                                                         : hfdem::OutputMode::fresh);
    hfdem::install_stop_signal_handlers();
    hfdem::RunOptions options;
    options.threads = threads;
    options.quiet = quiet;
    options.checkpoint_file = std::filesystem::path(out_dir) / hfdem::checkpoint_file_name;
    options.resume = resume;
    options.stop_signal = hfdem::requested_stop_signal;
    hfdem::ScenarioResult result = hfdem::run_scenario(config, options);
    result.summary["case_file"] = case_file;
    hfdem::write_scenario_result(out_dir, result);
    if (result.stop_signal != 0) {
        std::cerr << fmt::format("hfdem: {}: wrote the checkpoint {} and a partial report to "
                                 "{}; continue with: hfdem run {} --out {} --resume\n",
                                 result.summary["stop_reason"].get<std::string>(),
                                 options.checkpoint_file.string(), out_dir, case_file, out_dir);
        return 128 + result.stop_signal;
    }
    if (!quiet)
        std::cerr << "wrote " << out_dir << "/summary.json\n";
    std::cout << result.summary.dump(2) << "\n";
    return 0;
}

int command_check(const std::string& case_file) {
    const hfdem::CaseConfig config = hfdem::load_case_file(case_file);
    hfdem::validate_case_with_specimen(config);
    std::cout << case_file << ": valid " << hfdem::scenario_name(config.scenario) << " case\n";
    return 0;
}

int command_pack(const std::string& case_file, const std::string& out_dir, bool overwrite) {
    const hfdem::CaseConfig config = hfdem::load_case_file(case_file);
    hfdem::prepare_output_directory(out_dir, overwrite ? hfdem::OutputMode::overwrite
                                                       : hfdem::OutputMode::fresh);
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

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"hfdem: flow-coupled distinct element simulation of hydraulic fracturing"};
    app.set_version_flag("--version", std::string("hfdem ") + hfdem::version_string);
    app.require_subcommand(1);

    std::string case_file, out_dir;
    int threads = 1;
    bool quiet = false, overwrite = false, resume = false;

    auto* run = app.add_subcommand("run", "run the scenario of a case file");
    run->add_option("case", case_file, "case file (TOML)")->required();
    run->add_option("--out", out_dir, "output directory")->required();
    run->add_option("--threads", threads, "OpenMP threads")->check(CLI::Range(1, 1024));
    run->add_flag("--quiet", quiet, "no progress lines on stderr");
    auto* run_overwrite =
        run->add_flag("--overwrite", overwrite, "allow writing into a non-empty directory");
    run->add_flag("--resume", resume,
                  "continue the run whose checkpoint (checkpoint.bin) the --out directory holds")
        ->excludes(run_overwrite);

    auto* check = app.add_subcommand("check", "validate a case file, run nothing");
    check->add_option("case", case_file, "case file (TOML)")->required();

    auto* pack = app.add_subcommand("pack", "make and save the specimen only");
    pack->add_option("case", case_file, "case file (TOML)")->required();
    pack->add_option("--out", out_dir, "output directory")->required();
    pack->add_flag("--overwrite", overwrite, "allow writing into a non-empty directory");

    CLI11_PARSE(app, argc, argv);
    try {
        if (run->parsed())
            return command_run(case_file, out_dir, threads, quiet, overwrite, resume);
        if (check->parsed())
            return command_check(case_file);
        if (pack->parsed())
            return command_pack(case_file, out_dir, overwrite);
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
