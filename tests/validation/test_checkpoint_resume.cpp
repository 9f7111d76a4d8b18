// Long runs through the command line: a run killed with SIGTERM and resumed ends with
// the files of an uninterrupted run, byte for byte; damaged or foreign checkpoints are
// refused; 1 and 2 threads, and two runs, give the same files.
#include "../support/run_hfdem.hpp"
#include "../support/scratch_directory.hpp"
#include "../support/text_files.hpp"
#include "io/case_config.hpp"
#include "io/checkpoint.hpp"
#include "io/output_directory.hpp"
#include "scenarios/platen_test.hpp"
#include "scenarios/specimen_setup.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;
using hfdem::test::read;
using hfdem::test::write;
using namespace hfdem;

namespace {

// A tiny UCS test (about 140 particles; mass scaling makes it quasi-static in ~46000
// steps, under a second), with a checkpoint every 2000 steps.
const char* tiny_ucs = R"(scenario = "ucs"
[specimen]
outline = "rectangle"
width_mm = 12.0
height_mm = 24.0
radius_min_mm = 0.5
radius_max_mm = 1.0
seed = 1
[time]
density_scaling = 100.0
[loading]
strain_rate_per_s = 3.0
[output]
interval_steps = 100
[checkpoint]
interval_steps = 2000
[numerics]
parallel_min_items = 1
)";

const char* result_files[] = {"timeseries.csv", "cracks.csv", "particles.csv", "bonds.csv"};

using hfdem::test::Outcome;
using hfdem::test::run_hfdem;

fs::path scratch(const std::string& name) {
    return hfdem::test::scratch_directory("checkpoint", name);
}

std::string run_args(const fs::path& case_file, const fs::path& out) {
    return "run " + case_file.string() + " --quiet --no-plots --out " + out.string();
}

// summary.json without the keys that time the run (and `threads` when asked).
nlohmann::ordered_json untimed_summary(const fs::path& dir, bool drop_threads = false) {
    auto summary = nlohmann::ordered_json::parse(read(dir / "summary.json"));
    summary.erase("wall_time_s");
    summary.erase("particle_steps_per_s");
    if (drop_threads)
        summary.erase("threads");
    return summary;
}

// The final checkpoint without the wall time it carries: the whole state, bit for bit.
std::string untimed_checkpoint(const fs::path& dir, const CaseConfig& config) {
    Checkpoint c = read_checkpoint(dir / checkpoint_file_name, case_fingerprint(config));
    c.wall_seconds = 0.0;
    return encode_checkpoint(c);
}

void expect_same_results(const fs::path& a, const fs::path& b, const CaseConfig& config,
                         bool drop_threads = false) {
    for (const char* name : result_files)
        EXPECT_TRUE(read(a / name) == read(b / name)) << name << " differs";
    EXPECT_EQ(untimed_summary(a, drop_threads).dump(2), untimed_summary(b, drop_threads).dump(2));
    EXPECT_TRUE(untimed_checkpoint(a, config) == untimed_checkpoint(b, config))
        << "the final states differ";
}

// Starts hfdem with its output to `log`; returns the child's pid.
pid_t spawn_hfdem(const std::vector<std::string>& arguments, const fs::path& log) {
    std::vector<std::string> argv_text = {HFDEM_BINARY};
    argv_text.insert(argv_text.end(), arguments.begin(), arguments.end());
    std::vector<char*> argv;
    for (auto& a : argv_text)
        argv.push_back(a.data());
    argv.push_back(nullptr);
    const pid_t pid = fork();
    if (pid == 0) {
        const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ::dup2(fd, STDOUT_FILENO);
        ::dup2(fd, STDERR_FILENO);
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    return pid;
}

// Waits (polling) until `path` exists or the child has exited; true if it exists.
bool wait_for_file(const fs::path& path, pid_t child) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < deadline) {
        if (fs::exists(path))
            return true;
        int status = 0;
        if (::waitpid(child, &status, WNOHANG) == child)
            return false;
        std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    return false;
}

int wait_exit_code(pid_t child) {
    int status = 0;
    ::waitpid(child, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 1000 + WTERMSIG(status);
}

struct TinyCase {
    fs::path dir, case_file;
    CaseConfig config;
    explicit TinyCase(const std::string& name, const std::string& text = tiny_ucs)
        : dir(scratch(name)), case_file(dir / "case.toml") {
        write(case_file, text);
        config = load_case_file(case_file.string());
    }
};

} // namespace

TEST(CheckpointResume, RunKilledBySigtermResumesToTheUninterruptedResult) {
    TinyCase c("kill");
    const Outcome reference = run_hfdem(run_args(c.case_file, c.dir / "reference"));
    ASSERT_EQ(reference.exit_code, 0) << reference.output;

    // Kill it once its first periodic checkpoint (step 2000 of ~46000) is on disk.
    const fs::path out = c.dir / "killed";
    const pid_t child =
        spawn_hfdem({"run", c.case_file.string(), "--quiet", "--no-plots", "--out", out.string()},
                    c.dir / "killed.log");
    ASSERT_TRUE(wait_for_file(out / checkpoint_file_name, child)) << read(c.dir / "killed.log");
    ::kill(child, SIGTERM);
    ASSERT_EQ(wait_exit_code(child), 128 + SIGTERM) << read(c.dir / "killed.log");

    // A partial report, marked as such, with the checkpoint of the step it stopped at.
    const auto partial = nlohmann::json::parse(read(out / "summary.json"));
    EXPECT_TRUE(partial["interrupted"].get<bool>());
    EXPECT_EQ(partial["stop_reason"].get<std::string>().rfind("interrupted by SIGTERM", 0), 0u);
    const auto total_steps =
        nlohmann::json::parse(read(c.dir / "reference" / "summary.json"))["steps"].get<int>();
    EXPECT_LT(partial["steps"].get<int>(), total_steps);
    for (const char* name : result_files)
        EXPECT_TRUE(fs::exists(out / name)) << name;
    EXPECT_NE(read(c.dir / "killed.log").find("--resume"), std::string::npos);
    const Checkpoint at_stop =
        read_checkpoint(out / checkpoint_file_name, case_fingerprint(c.config));
    EXPECT_EQ(at_stop.simulation.step, partial["steps"].get<int>());

    // A non-empty directory needs --resume (or --overwrite).
    EXPECT_NE(run_hfdem(run_args(c.case_file, out)).output.find("not empty"), std::string::npos);
    const Outcome resumed = run_hfdem(run_args(c.case_file, out) + " --resume");
    ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
    EXPECT_FALSE(nlohmann::json::parse(read(out / "summary.json"))["interrupted"].get<bool>());
    expect_same_results(out, c.dir / "reference", c.config);
}

TEST(CheckpointResume, StopInsideAnOutputIntervalResumesBitIdentically) {
    // In process, stopping after the first burst of steps: step 16, inside the first
    // output interval of 100 steps (the command-line test stops where it may).
    TinyCase c("bursts");
    RunOptions options;
    options.quiet = true;
    const ScenarioResult reference = run_ucs(c.config, options);
    const fs::path reference_dir = c.dir / "reference";
    fs::create_directories(reference_dir);
    write_scenario_result(reference_dir, reference);

    const fs::path out = c.dir / "stopped";
    fs::create_directories(out);
    options.checkpoint_file = out / checkpoint_file_name;
    options.stop_signal = [] { return SIGINT; }; // asked at the first look
    const ScenarioResult partial = run_ucs(c.config, options);
    EXPECT_EQ(partial.stop_signal, SIGINT);
    EXPECT_TRUE(partial.summary["interrupted"].get<bool>());
    const auto stopped_at = partial.summary["steps"].get<std::int64_t>();
    EXPECT_GT(stopped_at, 0);
    EXPECT_NE(stopped_at % c.config.output.interval_steps, 0) << stopped_at;

    options.resume = true;
    options.stop_signal = nullptr;
    const ScenarioResult resumed = run_ucs(c.config, options);
    EXPECT_EQ(resumed.stop_signal, 0);
    write_scenario_result(out, resumed);
    for (const char* name : result_files)
        EXPECT_TRUE(read(out / name) == read(reference_dir / name))
            << name << " differs after a stop at step " << stopped_at;
    EXPECT_EQ(untimed_summary(out).dump(2), untimed_summary(reference_dir).dump(2));
}

TEST(CheckpointResume, SecondSignalExitsAtOnce) {
    TinyCase c("second-signal");
    const fs::path out = c.dir / "out";
    const pid_t child =
        spawn_hfdem({"run", c.case_file.string(), "--quiet", "--no-plots", "--out", out.string()},
                    c.dir / "log");
    ASSERT_TRUE(wait_for_file(out / checkpoint_file_name, child)) << read(c.dir / "log");
    // Two different signals (two of one kind merge while pending), both pending while
    // the child is stopped, so that it cannot finish its graceful stop in between.
    ::kill(child, SIGSTOP);
    ::kill(child, SIGINT);
    ::kill(child, SIGTERM);
    ::kill(child, SIGCONT);
    const int code = wait_exit_code(child);
    EXPECT_TRUE(code == 128 + SIGINT || code == 128 + SIGTERM) << code;
    const std::string log = read(c.dir / "log");
    EXPECT_NE(log.find("second signal"), std::string::npos) << log;
    EXPECT_EQ(log.find("partial report"), std::string::npos) << log;
}

namespace {
// The tiny case stopped at 0.05 % strain: a few thousand steps.
std::string short_case() {
    std::string text = tiny_ucs;
    const std::string rate = "strain_rate_per_s = 3.0\n";
    text.replace(text.find(rate), rate.size(), rate + "max_strain = 0.0005\n");
    return text;
}

// A finished short run whose checkpoint the refusal tests damage.
struct ShortRun : TinyCase {
    fs::path out;
    std::string checkpoint;
    explicit ShortRun(const std::string& name) : TinyCase(name, short_case()), out(dir / "out") {
        const Outcome o = run_hfdem(run_args(case_file, out));
        EXPECT_EQ(o.exit_code, 0) << o.output;
        checkpoint = read(out / checkpoint_file_name);
    }
    Outcome resume() { return run_hfdem(run_args(case_file, out) + " --resume"); }
};

void expect_refused(const Outcome& o, const fs::path& checkpoint, const std::string& reason) {
    EXPECT_EQ(o.exit_code, 4) << o.output;
    EXPECT_NE(o.output.find(checkpoint.string()), std::string::npos) << o.output;
    EXPECT_NE(o.output.find(reason), std::string::npos) << o.output;
}
} // namespace

TEST(CheckpointResume, ResumingAFinishedRunReproducesItsResults) {
    ShortRun run("finished");
    const std::string timeseries = read(run.out / "timeseries.csv");
    const auto summary = untimed_summary(run.out);
    const Outcome again = run.resume();
    ASSERT_EQ(again.exit_code, 0) << again.output;
    EXPECT_TRUE(read(run.out / "timeseries.csv") == timeseries);
    EXPECT_EQ(untimed_summary(run.out).dump(2), summary.dump(2));
}

TEST(CheckpointRefusal, FlippedByteIsRefused) {
    ShortRun run("flipped");
    std::string damaged = run.checkpoint;
    damaged[damaged.size() / 2] = static_cast<char>(damaged[damaged.size() / 2] ^ 0x01);
    write(run.out / checkpoint_file_name, damaged);
    expect_refused(run.resume(), run.out / checkpoint_file_name, "checksum mismatch");
}

TEST(CheckpointRefusal, TruncatedCheckpointIsRefused) {
    ShortRun run("truncated");
    write(run.out / checkpoint_file_name, run.checkpoint.substr(0, run.checkpoint.size() / 3));
    expect_refused(run.resume(), run.out / checkpoint_file_name, "truncated");
}

TEST(CheckpointRefusal, OtherFormatVersionIsRefused) {
    ShortRun run("version");
    std::string other = run.checkpoint;
    other[8] = static_cast<char>(other[8] + 1);
    write(run.out / checkpoint_file_name, other);
    expect_refused(run.resume(), run.out / checkpoint_file_name, "format version");
    // A checkpoint of format 1 (before the fluid stage and the scenario section) cannot be
    // resumed.
    other[8] = 1;
    write(run.out / checkpoint_file_name, other);
    expect_refused(run.resume(), run.out / checkpoint_file_name,
                   "format version 1, but this hfdem reads version 5: it was written by an older "
                   "hfdem, whose state this one cannot resume");
}

TEST(CheckpointRefusal, CheckpointOfAnotherCaseIsRefused) {
    ShortRun run("other-case");
    for (const auto& [from, to] : {std::pair<std::string, std::string>{"seed = 1", "seed = 2"},
                                   {"[time]", "[rock]\nyoung_modulus_gpa = 70\n[time]"}}) {
        std::string text = short_case();
        text.replace(text.find(from), from.size(), to);
        const fs::path other = run.dir / "other.toml";
        write(other, text);
        expect_refused(run_hfdem(run_args(other, run.out) + " --resume"),
                       run.out / checkpoint_file_name, "written for another case");
    }
    // The checkpoint intervals are not part of the case: changing them is allowed.
    std::string intervals = short_case();
    intervals.replace(intervals.find("interval_steps = 2000"), 21, "interval_steps = 300");
    write(run.dir / "intervals.toml", intervals);
    EXPECT_EQ(run_hfdem(run_args(run.dir / "intervals.toml", run.out) + " --resume").exit_code, 0);
}

TEST(CheckpointRefusal, ResumeWithoutACheckpointIsAnError) {
    TinyCase c("no-checkpoint");
    const fs::path empty = c.dir / "empty";
    fs::create_directories(empty);
    const Outcome o = run_hfdem(run_args(c.case_file, empty) + " --resume");
    EXPECT_EQ(o.exit_code, 4) << o.output;
    EXPECT_NE(o.output.find("holds no checkpoint.bin"), std::string::npos) << o.output;
    const Outcome missing = run_hfdem(run_args(c.case_file, c.dir / "missing") + " --resume");
    EXPECT_EQ(missing.exit_code, 4) << missing.output;
    EXPECT_NE(missing.output.find("does not exist"), std::string::npos) << missing.output;
    EXPECT_FALSE(fs::exists(c.dir / "missing"));
    EXPECT_NE(run_hfdem(run_args(c.case_file, empty) + " --resume --overwrite").exit_code, 0);
}

TEST(Determinism, OneAndTwoThreadsAndTwoRunsGiveIdenticalFiles) {
    TinyCase c("threads");
    ASSERT_EQ(run_hfdem(run_args(c.case_file, c.dir / "one") + " --threads 1").exit_code, 0);
    ASSERT_EQ(run_hfdem(run_args(c.case_file, c.dir / "two") + " --threads 2").exit_code, 0);
    ASSERT_EQ(run_hfdem(run_args(c.case_file, c.dir / "again") + " --threads 1").exit_code, 0);
    expect_same_results(c.dir / "one", c.dir / "two", c.config, true);
    expect_same_results(c.dir / "one", c.dir / "again", c.config);
}

namespace {

// A 12 x 12 mm bonded specimen (r 0.5-1.0 mm, about 60 particles) between platens,
// with a 4 mm borehole when asked for.
CaseConfig fluid_specimen_case(double borehole_diameter) {
    CaseConfig config;
    config.packing.shape.width = 12e-3;
    config.packing.shape.height = 12e-3;
    config.packing.shape.borehole_diameter = borehole_diameter;
    config.packing.radius_min = 0.5e-3;
    config.packing.radius_max = 1.0e-3;
    config.packing.seed = 3;
    config.time.density_scaling = 100.0;
    config.numerics.parallel_min_items = 1; // loops split even on this small system
    return config;
}

// Left at 1 MPa, right drained, top and bottom sealed; g_s = r_min / 2 (the skin).
FluidParameters fluid_case_parameters(const CaseConfig& config) {
    FluidParameters params;
    params.separation_limit = 0.5 * config.packing.radius_min;
    params.boundaries[static_cast<std::size_t>(WallSide::left)] = {
        FluidBoundaryKind::fixed_pressure, 1.0e6};
    params.boundaries[static_cast<std::size_t>(WallSide::right)] = {
        FluidBoundaryKind::fixed_pressure, 0.0};
    return params;
}

// The top platen is driven down fast (an impact more than a quasi-static test: only
// determinism is looked at here), so that pairs come into contact and the flow network
// changes.
std::unique_ptr<Simulation> fluid_specimen(const CaseConfig& config, double platen_speed) {
    std::unique_ptr<Simulation> sim =
        std::move(build_specimen(config, {false, false, true, true}).simulation);
    sim->walls()[WallSide::top].control = WallControl::velocity;
    sim->walls()[WallSide::top].inward_velocity = platen_speed;
    return sim;
}

std::vector<std::int32_t> ring_of(const CaseConfig& config) {
    const Packing packing = pack_specimen(config.packing);
    std::vector<std::int32_t> ring;
    for (std::size_t k = 0; k < packing.roles.size(); ++k)
        if (packing.roles[k] == PackingRole::borehole_ring)
            ring.push_back(static_cast<std::int32_t>(k));
    return ring;
}

std::uint64_t bits(double v) {
    return std::bit_cast<std::uint64_t>(v);
}

Checkpoint fluid_checkpoint(const Simulation& sim) {
    Checkpoint c;
    c.case_fingerprint = 7;
    c.hfdem_version = "test";
    c.simulation = sim.state();
    return c;
}

// Runs `before` steps with the fluid on (every domain saturated at the start when
// asked, so that pressures build up from the left boundary at once), checkpoints
// through the codec, restores into a freshly built specimen and runs `after` more
// steps on both: every bit the same.
void expect_fluid_resume_bit_identical(double borehole_diameter, bool saturated, double speed,
                                       std::int64_t before, std::int64_t after) {
    const CaseConfig config = fluid_specimen_case(borehole_diameter);
    const FluidParameters params = fluid_case_parameters(config);
    const std::vector<std::int32_t> ring = ring_of(config);
    ASSERT_EQ(ring.empty(), borehole_diameter == 0.0);
    const double width = config.packing.shape.width, height = config.packing.shape.height;

    const std::unique_ptr<Simulation> original = fluid_specimen(config, speed);
    original->enable_fluid(params, ring, width, height);
    if (saturated)
        original->fluid().saturate_all();
    if (!ring.empty()) {
        // About 1e-3 of the hole's volume over the run: a pressure of the order of a
        // MPa in the cavity (K_f = 2 GPa), if none leaked.
        const double hole =
            0.25 * std::acos(-1.0) * borehole_diameter * borehole_diameter * config.rock.thickness;
        original->fluid().set_injection_rate(
            1e-3 * hole / (static_cast<double>(before + after) * original->time_step()));
    }
    original->run(before);

    const Checkpoint saved = fluid_checkpoint(*original);
    ASSERT_TRUE(saved.simulation.fluid.enabled);
    const Checkpoint decoded = decode_checkpoint(encode_checkpoint(saved), 7, "fluid.bin");
    const std::unique_ptr<Simulation> restored = fluid_specimen(config, speed);
    restored->restore(decoded.simulation, &params);
    EXPECT_TRUE(encode_checkpoint(fluid_checkpoint(*restored)) == encode_checkpoint(saved))
        << "the restored state differs from the saved one";

    original->run(after);
    restored->run(after);
    const SimulationState a = original->state();
    const SimulationState b = restored->state();
    ASSERT_EQ(b.step, before + after);
    ASSERT_EQ(a.particles.size(), b.particles.size());
    for (std::size_t k = 0; k < a.particles.size(); ++k) {
        ASSERT_EQ(bits(a.particles.position[k].x), bits(b.particles.position[k].x)) << k;
        ASSERT_EQ(bits(a.particles.position[k].y), bits(b.particles.position[k].y)) << k;
    }
    const DomainInventory& ia = a.fluid.inventory;
    const DomainInventory& ib = b.fluid.inventory;
    ASSERT_EQ(ia.size(), ib.size());
    ASSERT_GT(ia.size(), 0u);
    for (std::size_t d = 0; d < ia.size(); ++d) {
        ASSERT_EQ(bits(ia.fluid_volume[d]), bits(ib.fluid_volume[d])) << d;
        ASSERT_EQ(bits(ia.pressure[d]), bits(ib.pressure[d])) << d;
    }
    EXPECT_EQ(bits(a.fluid.balance.injected.sum), bits(b.fluid.balance.injected.sum));
    EXPECT_EQ(bits(a.fluid.balance.injected.compensation),
              bits(b.fluid.balance.injected.compensation));
    for (std::size_t side = 0; side < 4; ++side) {
        EXPECT_EQ(bits(a.fluid.balance.outflow[side].sum), bits(b.fluid.balance.outflow[side].sum));
        EXPECT_EQ(bits(a.fluid.balance.outflow[side].compensation),
                  bits(b.fluid.balance.outflow[side].compensation));
    }
    // And the rest of the state, bit for bit.
    EXPECT_TRUE(encode_checkpoint(fluid_checkpoint(*original)) ==
                encode_checkpoint(fluid_checkpoint(*restored)))
        << "the final states differ";

    // Not two frozen states: the particles moved, fluid crossed the boundary, the
    // domains hold pressure and the network changed after the restore (a topology
    // change rebuilds it from the restored one).
    EXPECT_NE(bits(a.particles.position[0].x), bits(saved.simulation.particles.position[0].x));
    const auto left = static_cast<std::size_t>(WallSide::left);
    EXPECT_NE(bits(a.fluid.balance.outflow[left].value()),
              bits(saved.simulation.fluid.balance.outflow[left].value()));
    EXPECT_GT(*std::max_element(ia.pressure.begin(), ia.pressure.end()), 0.0);
    EXPECT_GT(a.fluid.topology_changes, saved.simulation.fluid.topology_changes)
        << "no topology change after the checkpoint: drive the platen faster";
    if (!ring.empty()) {
        EXPECT_GT(a.fluid.balance.injected.value(),
                  saved.simulation.fluid.balance.injected.value());
        const std::int32_t hole = original->fluid().borehole_domain();
        ASSERT_GE(hole, 0);
        EXPECT_EQ(ia.kind[static_cast<std::size_t>(hole)], DomainKind::cavity);
    }
}

} // namespace

TEST(CheckpointResume, FluidRunResumesBitIdentically) {
    // Left 1 MPa, right drained, no borehole; the platen moves at 3 m/s for 600 steps.
    expect_fluid_resume_bit_identical(0.0, true, 3.0, 300, 300);
}

TEST(CheckpointResume, FluidRunWithInjectionResumesBitIdentically) {
    // The same with a 4 mm borehole and a constant injection into it, at 2.5 m/s (faster
    // crushes the hole's cell at the pairwise-implicit step).
    expect_fluid_resume_bit_identical(4e-3, false, 2.5, 300, 300);
}
