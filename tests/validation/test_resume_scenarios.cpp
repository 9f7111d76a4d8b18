// The resume guarantee (docs/long-runs.md) through the command line, for the scenarios
// with phases: a hydraulic-fracturing run and a permeability test, each interrupted in
// its phases by SIGTERM (a graceful stop: a checkpoint, a partial report, exit 143) or
// SIGKILL (no warning: the last periodic checkpoint is what is left) and continued with
// --resume, end with the results of an uninterrupted run: summary.json equal but for
// the session's fields, every other result file (the tables, snapshots.pvd, every
// snapshots/*.vtp, the stress maps) byte for byte. Also an interrupted `hfdem cases`
// batch run again, and --resume on a finished run.
//
// The kill moments are chosen by watching the run, never by the clock (the machine may
// be busy): the step of the checkpoint the child last wrote, or the progress messages on
// its stderr. Which phase each resume started in is read from the checkpoint it resumed
// (the scenario's section) and checked against its "resuming from ... at step N" line
// and the uninterrupted run's summary; each interruption prints a [landed] line.

#include "../support/scratch_directory.hpp"
#include "../support/text_files.hpp"
#include "../support/tiny_cases.hpp"
#include "../support/untimed_summary.hpp"
#include "io/case_config.hpp"
#include "io/checkpoint.hpp"
#include "scenarios/hydrofrac_recorder.hpp"
#include "scenarios/permeability_recorder.hpp"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <functional>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

extern char** environ;

namespace fs = std::filesystem;
using hfdem::test::read;
using hfdem::test::write;
using namespace hfdem;

namespace {

// A checkpoint every 1200 steps; the output intervals (100 steps, and the confinement's
// blocks of 100 and 500) divide it and the confinement ends on a multiple of 100, so the
// periodic checkpoints of an uninterrupted run fall on multiples of 1200.
constexpr std::int64_t checkpoint_grid = 1200;

// The tiny hydrofrac case: 24 x 24 mm (255 particles), 10/5 MPa, R = 4e4 MPa/s, 4 ms of
// injection with the edge criterion off, so that the fracture crosses the specimen and
// the fluid reaches its sides before the run stops on injection.max_time_s; a scheduled
// snapshot every 5000 injection steps. About 11700 steps, under a second: the confinement
// ends at step 5500, cracks start near 6450 and the fluid is at the boundary near 7290.
const std::string hydrofrac_case = test::tiny_hydrofrac_specimen(24.0, 1) + R"([output]
interval_steps = 100
snapshot_interval_steps = 5000
[fluid]
zero_load_aperture_m = 5.775e-7
[confinement]
stress_x_mpa = 10.0
stress_y_mpa = 5.0
ramp_steps = 3000
[injection]
pressurizing_rate_mpa_s = 40000.0
max_time_s = 0.004
stop_at_edge = false
stop_at_fluid_boundary = false
stop_pressure_fraction = 0.01
[checkpoint]
interval_steps = 1200
)";

// The small permeameter of test_permeability_scenario.cpp (40 x 20 mm, 389 particles)
// confined at 2 MPa, with slowly growing fluid steps (about 2600 per steady phase) so
// that each phase lasts long enough to be interrupted in: confinement to step 10500,
// frozen, 2000 coupled settling steps, settled; under a second.
const std::string permeability_case = R"(scenario = "permeability"
title = "small confined permeameter"
[specimen]
outline = "rectangle"
width_mm = 40.0
height_mm = 20.0
radius_min_mm = 0.5
radius_max_mm = 1.0
seed = 1
[time]
density_scaling = 100.0
[output]
interval_steps = 100
[fluid.boundary]
left = "fixed_pressure"
left_pressure_mpa = 0.2
right = "fixed_pressure"
right_pressure_mpa = 0.1
bottom = "no_flow"
top = "no_flow"
[confinement]
stress_x_mpa = 2.0
stress_y_mpa = 2.0
ramp_steps = 3000
[permeability]
settle_max_steps = 2000
fluid_step_growth = 1.005
max_fluid_steps = 20000
[checkpoint]
interval_steps = 1200
)";

const char* signal_name(int signal) {
    return signal == SIGKILL ? "SIGKILL" : signal == SIGTERM ? "SIGTERM" : "a signal";
}

// `hfdem run CASE --out OUT` on one thread, without figures.
std::vector<std::string> run_arguments(const fs::path& case_file, const fs::path& out,
                                       bool quiet = true) {
    std::vector<std::string> a = {"run", case_file.string(), "--out", out.string(), "--threads",
                                  "1",   "--no-plots"};
    if (quiet)
        a.emplace_back("--quiet");
    return a;
}

std::vector<std::string> with(std::vector<std::string> arguments, const std::string& flag) {
    arguments.push_back(flag);
    return arguments;
}

// A child hfdem process with its stdout and stderr in a log file, and `environment`
// ("NAME=value") added to its environment. Killed (SIGKILL) if still running when it
// goes, so that a failed assertion leaves no process behind.
class Child {
  public:
    Child(const std::vector<std::string>& arguments, fs::path log,
          const std::vector<std::string>& environment = {})
        : log_(std::move(log)) {
        std::vector<std::string> words = {HFDEM_BINARY};
        words.insert(words.end(), arguments.begin(), arguments.end());
        std::vector<char*> argv;
        for (std::string& w : words)
            argv.push_back(w.data());
        argv.push_back(nullptr);
        std::vector<std::string> variables = environment;
        std::vector<char*> envp;
        for (char** e = environ; *e != nullptr; ++e)
            envp.push_back(*e);
        for (std::string& v : variables)
            envp.push_back(v.data());
        envp.push_back(nullptr);
        pid_ = ::fork();
        if (pid_ == 0) {
            const int fd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
            ::dup2(fd, STDOUT_FILENO);
            ::dup2(fd, STDERR_FILENO);
            ::execve(argv[0], argv.data(), envp.data());
            ::_exit(127);
        }
    }
    ~Child() {
        if (running()) {
            ::kill(pid_, SIGKILL);
            int status = 0;
            ::waitpid(pid_, &status, 0);
        }
    }
    Child(const Child&) = delete;
    Child& operator=(const Child&) = delete;

    std::string output() const { return read(log_); }
    void signal(int number) const { ::kill(pid_, number); }

    // Whether it still runs (reaps it once it has ended).
    bool running() {
        if (exit_code_ || pid_ <= 0)
            return false;
        int status = 0;
        if (::waitpid(pid_, &status, WNOHANG) != pid_)
            return true;
        exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        return false;
    }
    // Its exit code (128 + N when signal N ended it, as a shell says), waiting at most
    // `seconds`; nullopt if it still runs then.
    std::optional<int> wait(double seconds = 120.0) {
        const auto deadline =
            std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
        while (running() && std::chrono::steady_clock::now() < deadline)
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        return exit_code_;
    }

  private:
    fs::path log_;
    pid_t pid_ = -1;
    std::optional<int> exit_code_;
};

struct Finished {
    int exit_code = -1; // -1: still running after the time allowed (then killed)
    std::string output;
};

// Runs hfdem to its end; a run still going after `seconds` is killed.
Finished run_to_end(const std::vector<std::string>& arguments, const fs::path& log,
                    const std::vector<std::string>& environment = {}, double seconds = 120.0) {
    Child child(arguments, log, environment);
    const std::optional<int> code = child.wait(seconds);
    return {code.value_or(-1), child.output()};
}

// The checkpoint at `file`, or nullopt while there is none (or it cannot be read).
std::optional<Checkpoint> try_read_checkpoint(const fs::path& file, std::uint64_t fingerprint) {
    if (!fs::exists(file))
        return std::nullopt;
    try {
        return read_checkpoint(file, fingerprint);
    } catch (const std::exception&) {
        return std::nullopt;
    }
}

// Waits until the child has written a checkpoint at step `step` or later (looking at the
// file each time it is replaced); false when the child ended first, or after 60 s.
bool wait_for_checkpoint(Child& child, const fs::path& file, std::uint64_t fingerprint,
                         std::int64_t step) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    struct stat seen {};
    while (child.running() && std::chrono::steady_clock::now() < deadline) {
        struct stat now {};
        if (::stat(file.c_str(), &now) == 0 &&
            (now.st_ino != seen.st_ino || now.st_mtim.tv_sec != seen.st_mtim.tv_sec ||
             now.st_mtim.tv_nsec != seen.st_mtim.tv_nsec)) {
            if (const auto c = try_read_checkpoint(file, fingerprint)) {
                seen = now;
                if (c->simulation.step >= step)
                    return true;
            }
        }
        std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
    return false;
}

// Waits until the child's output holds `text`; false when it ended first, or after 60 s.
bool wait_for_message(Child& child, const std::string& text) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (child.running() && std::chrono::steady_clock::now() < deadline) {
        if (child.output().find(text) != std::string::npos)
            return true;
        std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
    return false;
}

// N of "[SCENARIO] resuming from FILE at step N (t = ...)", or -1.
std::int64_t resumed_step(const std::string& output) {
    const auto line = output.find("] resuming from ");
    if (line == std::string::npos)
        return -1;
    const auto at = output.find(" at step ", line);
    return at == std::string::npos ? -1 : std::stoll(output.substr(at + 9));
}

using test::untimed_summary;

// The result files of a run directory, relative, sorted: all but summary.json (compared
// as JSON), the resolved case.toml (compared by its fingerprint), the checkpoint, a
// batch's run.log and batch.json and the figures.
std::vector<std::string> result_files(const fs::path& dir) {
    std::vector<std::string> files;
    for (const auto& entry : fs::recursive_directory_iterator(dir)) {
        if (!entry.is_regular_file())
            continue;
        const std::string name = fs::relative(entry.path(), dir).generic_string();
        if (name == "summary.json" || name == "case.toml" || name == checkpoint_file_name ||
            name == "run.log" || name == "batch.json" || name.starts_with("figures/"))
            continue;
        files.push_back(name);
    }
    std::sort(files.begin(), files.end());
    return files;
}

// Where two texts first differ: "line N: 'a' vs 'b'".
std::string first_difference(const std::string& a, const std::string& b) {
    std::istringstream sa(a), sb(b);
    std::string la, lb;
    for (int line = 1;; ++line) {
        const bool more_a = static_cast<bool>(std::getline(sa, la));
        const bool more_b = static_cast<bool>(std::getline(sb, lb));
        if (!more_a && !more_b)
            return "no line differs (line endings?)";
        if (!more_a || !more_b || la != lb)
            return "line " + std::to_string(line) + ": '" + (more_a ? la.substr(0, 160) : "<end>") +
                   "' (resumed) vs '" + (more_b ? lb.substr(0, 160) : "<end>") + "' (reference)";
    }
}

// The final state without the wall time it carries.
std::string untimed_checkpoint(const fs::path& dir, std::uint64_t fingerprint) {
    Checkpoint c = read_checkpoint(dir / checkpoint_file_name, fingerprint);
    c.wall_seconds = 0.0;
    return encode_checkpoint(c);
}

// The resume guarantee: `resumed` holds the results of `reference`.
void expect_same_results(const fs::path& resumed, const fs::path& reference,
                         std::uint64_t fingerprint, const std::string& what) {
    const std::vector<std::string> files = result_files(reference);
    EXPECT_GT(files.size(), 5u);
    EXPECT_EQ(result_files(resumed), files) << what << ": other result files";
    for (const std::string& name : files) {
        if (!fs::exists(resumed / name))
            continue;
        const std::string a = read(resumed / name), b = read(reference / name);
        EXPECT_TRUE(a == b) << what << ": " << name << " differs, " << first_difference(a, b);
    }
    EXPECT_EQ(case_fingerprint(load_case_file((resumed / "case.toml").string())), fingerprint)
        << what << ": the resolved case.toml is another case";
    const auto a = untimed_summary(resumed), b = untimed_summary(reference);
    for (const auto& [key, value] : b.items())
        EXPECT_EQ(a.contains(key) ? a[key].dump() : "<none>", value.dump())
            << what << ": summary.json's " << key << " differs";
    EXPECT_EQ(a.size(), b.size()) << what << ": summary.json has other keys";
    EXPECT_TRUE(untimed_checkpoint(resumed, fingerprint) ==
                untimed_checkpoint(reference, fingerprint))
        << what << ": the final states (checkpoint.bin) differ";
}

// An uninterrupted run of a case, once per test program (a test suite's reference).
struct Reference {
    std::string name; // the scenario
    fs::path dir, case_file, out;
    std::uint64_t fingerprint = 0;
    nlohmann::json summary;
    double wall_seconds = 0.0;
    std::string error; // why there is none

    void make(const std::string& scenario, const std::string& text) {
        name = scenario;
        dir = test::scratch_directory("resume", name);
        case_file = dir / "case.toml";
        out = dir / "reference";
        write(case_file, text);
        fingerprint = case_fingerprint(load_case_file(case_file.string()));
        const auto start = std::chrono::steady_clock::now();
        const Finished o = run_to_end(run_arguments(case_file, out), dir / "reference.log");
        wall_seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (o.exit_code != 0)
            error = "the uninterrupted run failed (exit " + std::to_string(o.exit_code) +
                    "): " + o.output;
        else
            summary = nlohmann::json::parse(read(out / "summary.json"));
    }
    std::int64_t steps() const { return summary["steps"].get<std::int64_t>(); }
    // A step the summary reports, -1 when it holds none (null: the moment did not come).
    std::int64_t step_of(const char* key) const {
        const auto it = summary.find(key);
        return it != summary.end() && it->is_number() ? it->get<std::int64_t>() : -1;
    }
    // A periodic checkpoint's step near `fraction` of the run (at or before it).
    std::int64_t grid_step(double fraction) const {
        const auto at = static_cast<std::int64_t>(fraction * static_cast<double>(steps()));
        return std::max(checkpoint_grid, at / checkpoint_grid * checkpoint_grid);
    }
};

// How the child is to be stopped: the signal, and the moment (a wait on the child).
struct Interruption {
    std::string name; // its directory, and the [landed] line's label
    int signal = SIGTERM;
    std::function<bool(Child&)> moment;
    std::string moment_text; // for the messages
};

// Runs the case into REF.dir/NAME, waits for the moment, sends the signal and checks how
// the run ended: exit 143 with a partial report and the checkpoint of the step it
// stopped at, or (SIGKILL) exit 137 with a periodic checkpoint left. Then resumes it to
// its end and compares its results with the reference's. `resumed_from` is the checkpoint
// the resume started from, `describe` says where it is (printed as a [landed] line).
void interrupt_and_resume(const Reference& ref, const Interruption& how, bool watch_messages,
                          const std::function<std::string(const Checkpoint&)>& describe,
                          Checkpoint& resumed_from) {
    const fs::path out = ref.dir / how.name;
    const std::string what =
        ref.name + " " + how.name + " (" + signal_name(how.signal) + " " + how.moment_text + ")";
    {
        Child child(run_arguments(ref.case_file, out, !watch_messages),
                    ref.dir / (how.name + ".log"));
        ASSERT_TRUE(how.moment(child))
            << what << ": the run ended (or hung) before the moment came:\n"
            << child.output();
        child.signal(how.signal);
        const std::optional<int> code = child.wait();
        ASSERT_TRUE(code) << what << ": still running 120 s after the signal";
        if (how.signal == SIGKILL) {
            ASSERT_EQ(*code, 128 + SIGKILL) << what << ":\n" << child.output();
        } else {
            ASSERT_EQ(*code, 128 + how.signal) << what << ":\n" << child.output();
            const auto partial = nlohmann::json::parse(read(out / "summary.json"));
            EXPECT_TRUE(partial["interrupted"].get<bool>()) << what;
            EXPECT_NE(child.output().find("--resume"), std::string::npos) << child.output();
        }
    }
    const std::optional<Checkpoint> left =
        try_read_checkpoint(out / checkpoint_file_name, ref.fingerprint);
    ASSERT_TRUE(left) << what << ": no readable checkpoint left";
    resumed_from = *left;
    std::printf("[landed] %s: resumed in %s\n", what.c_str(), describe(resumed_from).c_str());
    std::fflush(stdout);
    if (how.signal != SIGKILL) {
        const auto partial = nlohmann::json::parse(read(out / "summary.json"));
        EXPECT_EQ(partial["steps"].get<std::int64_t>(), resumed_from.simulation.step) << what;
    }

    const Finished resumed =
        run_to_end(with(run_arguments(ref.case_file, out), "--resume"),
                   ref.dir / (how.name + "-resumed.log"), {}, 30.0 + 20.0 * ref.wall_seconds);
    ASSERT_EQ(resumed.exit_code, 0) << what << " (-1: still running, killed):\n" << resumed.output;
    EXPECT_EQ(resumed_step(resumed.output), resumed_from.simulation.step) << what << ":\n"
                                                                          << resumed.output;
    EXPECT_FALSE(nlohmann::json::parse(read(out / "summary.json"))["interrupted"].get<bool>());
    expect_same_results(out, ref.out, ref.fingerprint, what);
}

// Where a hydrofrac checkpoint is.
struct HydrofracPlace {
    HydrofracPhase phase = HydrofracPhase::confinement;
    bool initiated = false;   // the first crack of the injection seen
    bool at_boundary = false; // the fluid seen at a side
    std::int64_t step = 0;

    std::string text() const {
        if (phase == HydrofracPhase::confinement)
            return "the confinement";
        if (phase == HydrofracPhase::finished)
            return "the finished run";
        return at_boundary ? "the injection, after the fluid reached the boundary"
               : initiated ? "the injection, after initiation"
                           : "the injection, before initiation";
    }
};

HydrofracPlace hydrofrac_place(const Checkpoint& c) {
    const HydrofracRecorder rec = read_hydrofrac_section(c, "checkpoint.bin");
    return {rec.phase, rec.first_crack.index.has_value(), rec.fluid_front.step.has_value(),
            c.simulation.step};
}

const char* permeability_phase_name(PermeabilityPhase phase) {
    switch (phase) {
    case PermeabilityPhase::confinement:
        return "confinement";
    case PermeabilityPhase::frozen:
        return "frozen";
    case PermeabilityPhase::settling:
        return "settling";
    case PermeabilityPhase::settled:
        return "settled";
    case PermeabilityPhase::finished:
        return "finished";
    }
    return "?";
}

// The fluid-only phases have one phase step count each: the fluid steps so far.
std::string permeability_place(const Checkpoint& c) {
    const PermeabilityRecorder rec = read_permeability_section(c, "checkpoint.bin");
    std::string text = permeability_phase_name(rec.phase);
    if (rec.phase == PermeabilityPhase::frozen)
        text += ", fluid step " + std::to_string(rec.frozen.steps);
    if (rec.phase == PermeabilityPhase::settled)
        text += ", fluid step " + std::to_string(rec.settled.steps);
    return text + ", step " + std::to_string(c.simulation.step);
}

} // namespace

// ---------------------------------------------------------------------------------------
// The hydraulic-fracturing run.

class HydrofracResume : public ::testing::Test {
  protected:
    static void SetUpTestSuite() { ref_.make("hydrofrac", hydrofrac_case); }
    void SetUp() override {
        ASSERT_TRUE(ref_.error.empty()) << ref_.error;
        // What the interruptions rely on (else the case needs retuning): the phases, and
        // the interruptions' checkpoint grid off the confinement's last step (the case of
        // NoCheckpointAtTheStepTheConfinementConverges is tested on its own).
        ASSERT_GT(ref_.step_of("confinement_steps"), ref_.grid_step(0.3) + 1000) << ref_.summary;
        ASSERT_EQ(ref_.step_of("injection_start_step"), ref_.step_of("confinement_steps"));
        ASSERT_NE(ref_.step_of("confinement_steps") % checkpoint_grid, 0) << ref_.summary;
        ASSERT_GT(ref_.step_of("crack_initiation_step"), ref_.step_of("injection_start_step"));
        ASSERT_LT(ref_.step_of("crack_initiation_step"), ref_.grid_step(0.7)) << ref_.summary;
        ASSERT_GT(ref_.step_of("fluid_at_boundary_step"), 0) << ref_.summary;
        ASSERT_LT(ref_.step_of("fluid_at_boundary_step") + 1500, ref_.steps()) << ref_.summary;
        ASSERT_EQ(ref_.summary["stop_reason"], "injection.max_time_s reached");
    }

    // Interrupted once its checkpoint is at step `step` or later.
    static Interruption at_checkpoint(const std::string& name, int signal, std::int64_t step) {
        return {name, signal,
                [name, step](Child& child) {
                    return wait_for_checkpoint(child, ref_.dir / name / checkpoint_file_name,
                                               ref_.fingerprint, step);
                },
                "once its checkpoint was at step " + std::to_string(step) + " of " +
                    std::to_string(ref_.steps())};
    }
    HydrofracPlace interrupt(const Interruption& how) {
        Checkpoint from;
        interrupt_and_resume(
            ref_, how, false,
            [](const Checkpoint& c) {
                const HydrofracPlace place = hydrofrac_place(c);
                return place.text() + " at step " + std::to_string(place.step);
            },
            from);
        if (from.simulation.particles.size() == 0)
            return {HydrofracPhase::finished, false, false, -1};
        return hydrofrac_place(from);
    }

    static inline Reference ref_;
};

TEST_F(HydrofracResume, SigtermInTheConfinementAndInTheInjection) {
    // At about 30 % of the steps (the confinement ends at 40 %) and 70 % (the injection,
    // after initiation).
    const HydrofracPlace early =
        interrupt(at_checkpoint("sigterm-30", SIGTERM, ref_.grid_step(0.3)));
    EXPECT_EQ(early.phase, HydrofracPhase::confinement) << early.text() << " at " << early.step;
    const HydrofracPlace late =
        interrupt(at_checkpoint("sigterm-70", SIGTERM, ref_.grid_step(0.7)));
    EXPECT_EQ(late.phase, HydrofracPhase::injection) << late.text();
    EXPECT_TRUE(late.initiated) << late.text();
    EXPECT_GT(late.step, ref_.step_of("crack_initiation_step"));
}

TEST_F(HydrofracResume, SigkillAfterAPeriodicCheckpointInTheConfinementAndInTheInjection) {
    const HydrofracPlace early =
        interrupt(at_checkpoint("sigkill-30", SIGKILL, ref_.grid_step(0.3)));
    EXPECT_EQ(early.phase, HydrofracPhase::confinement) << early.text();
    EXPECT_EQ(early.step % checkpoint_grid, 0) << "not a periodic checkpoint: " << early.step;
    const HydrofracPlace late =
        interrupt(at_checkpoint("sigkill-70", SIGKILL, ref_.grid_step(0.7)));
    EXPECT_EQ(late.phase, HydrofracPhase::injection) << late.text();
    EXPECT_TRUE(late.initiated) << late.text();
    EXPECT_EQ(late.step % checkpoint_grid, 0) << "not a periodic checkpoint: " << late.step;
}

TEST_F(HydrofracResume, SigtermBeforeInitiationAndAfterTheFluidReachedTheBoundary) {
    // Between the injection's start and the first crack: the resumed run finds the
    // initiation and replays the before_initiation snapshot from its interval's start.
    // The first periodic checkpoint after the injection's start.
    const std::int64_t before =
        (ref_.step_of("injection_start_step") / checkpoint_grid + 1) * checkpoint_grid;
    ASSERT_LT(before, ref_.step_of("crack_initiation_step"));
    const HydrofracPlace early = interrupt(at_checkpoint("sigterm-injection", SIGTERM, before));
    EXPECT_EQ(early.phase, HydrofracPhase::injection) << early.text();
    // After the fluid reached a side (its crack apertures taken then).
    const HydrofracPlace late = interrupt(
        at_checkpoint("sigterm-boundary", SIGTERM, ref_.step_of("fluid_at_boundary_step")));
    EXPECT_TRUE(late.at_boundary) << late.text();
    EXPECT_GE(late.step, ref_.step_of("fluid_at_boundary_step"));
}

TEST_F(HydrofracResume, InterruptedCaseBatchResumesItsCase) {
    // A batch of one case (the same case file), SIGTERM to the batch while the case runs
    // (the batch passes it on), then the batch again: it resumes the case's checkpoint.
    const fs::path cases = ref_.dir / "cases", out = ref_.dir / "batch";
    write(cases / "tiny.toml", read(ref_.case_file));
    const std::vector<std::string> batch = {
        "cases", "--out", out.string(), "--cases-dir", cases.string(), "--threads", "1"};
    // No figures: the children's plots fail at once (a warning in run.log).
    const std::vector<std::string> no_figures = {"HFDEM_PYTHON=/bin/false"};
    {
        Child child(batch, ref_.dir / "batch-1.log", no_figures);
        ASSERT_TRUE(wait_for_checkpoint(child, out / "tiny" / checkpoint_file_name,
                                        ref_.fingerprint, ref_.grid_step(0.5)))
            << child.output();
        child.signal(SIGTERM);
        const std::optional<int> code = child.wait();
        ASSERT_TRUE(code);
        EXPECT_EQ(*code, 128 + SIGTERM) << child.output();
    }
    const auto record = nlohmann::json::parse(read(out / "tiny" / "batch.json"));
    EXPECT_EQ(record["exit_code"], 128 + SIGTERM) << record.dump(2);
    EXPECT_TRUE(nlohmann::json::parse(read(out / "tiny" / "summary.json"))["interrupted"]);
    const auto left = try_read_checkpoint(out / "tiny" / checkpoint_file_name, ref_.fingerprint);
    ASSERT_TRUE(left);
    const HydrofracPlace place = hydrofrac_place(*left);
    std::printf("[landed] hydrofrac batch, SIGTERM to the batch once its case's checkpoint was "
                "at step %lld: resumed in %s at step %lld\n",
                static_cast<long long>(ref_.grid_step(0.5)), place.text().c_str(),
                static_cast<long long>(place.step));

    const Finished again = run_to_end(batch, ref_.dir / "batch-2.log", no_figures);
    ASSERT_EQ(again.exit_code, 0) << again.output;
    EXPECT_NE(again.output.find("[cases] tiny: started (resuming its checkpoint)"),
              std::string::npos)
        << again.output;
    const std::string log = read(out / "tiny" / "run.log");
    EXPECT_NE(log.find("resuming from"), std::string::npos) << log;
    EXPECT_EQ(resumed_step(log), place.step) << log;
    expect_same_results(out / "tiny", ref_.out, ref_.fingerprint, "the batch's case");
}

// ---------------------------------------------------------------------------------------
// The permeability test.

class PermeabilityResume : public ::testing::Test {
  protected:
    static void SetUpTestSuite() { ref_.make("permeability", permeability_case); }
    void SetUp() override {
        ASSERT_TRUE(ref_.error.empty()) << ref_.error;
        ASSERT_GT(ref_.step_of("confinement_steps"), ref_.grid_step(0.3) + 2000) << ref_.summary;
        ASSERT_NE(ref_.step_of("confinement_steps") % checkpoint_grid, 0) << ref_.summary;
        ASSERT_EQ(ref_.step_of("coupled_steps"), 2000) << ref_.summary;
        ASSERT_EQ(ref_.summary["stop_reason"], "steady");
    }

    static Interruption at_checkpoint(const std::string& name, int signal, std::int64_t step) {
        return {name, signal,
                [name, step](Child& child) {
                    return wait_for_checkpoint(child, ref_.dir / name / checkpoint_file_name,
                                               ref_.fingerprint, step);
                },
                "once its checkpoint was at step " + std::to_string(step) + " of " +
                    std::to_string(ref_.steps())};
    }
    static Interruption at_message(const std::string& name, int signal, const std::string& text) {
        return {name, signal, [text](Child& child) { return wait_for_message(child, text); },
                "once it said \"" + text + "\""};
    }
    PermeabilityPhase interrupt(const Interruption& how) {
        Checkpoint from;
        interrupt_and_resume(ref_, how, true, permeability_place, from);
        if (from.simulation.particles.size() == 0)
            return PermeabilityPhase::finished;
        return read_permeability_section(from, "checkpoint.bin").phase;
    }

    static inline Reference ref_;
};

TEST_F(PermeabilityResume, SigtermInTheConfinementAndInEachFluidPhase) {
    EXPECT_EQ(interrupt(at_checkpoint("sigterm-30", SIGTERM, ref_.grid_step(0.3))),
              PermeabilityPhase::confinement);
    // The fluid phases look at the stop request after every fluid step.
    EXPECT_EQ(interrupt(at_message("sigterm-frozen", SIGTERM, "] fluid on:")),
              PermeabilityPhase::frozen);
    EXPECT_EQ(interrupt(at_message("sigterm-settling", SIGTERM, "] steady after")),
              PermeabilityPhase::settling);
    EXPECT_EQ(interrupt(at_message("sigterm-settled", SIGTERM, " coupled steps, kinetic")),
              PermeabilityPhase::settled);
}

TEST_F(PermeabilityResume, SigkillAfterAPeriodicCheckpointInTheConfinementAndTheSettling) {
    EXPECT_EQ(interrupt(at_checkpoint("sigkill-30", SIGKILL, ref_.grid_step(0.3))),
              PermeabilityPhase::confinement);
    // Killed in the last fluid phase: it resumes from the settling's periodic checkpoint
    // and takes the rest of the settling and the whole last phase again.
    EXPECT_EQ(interrupt(at_message("sigkill-settled", SIGKILL, " coupled steps, kinetic")),
              PermeabilityPhase::settling);
}

// ---------------------------------------------------------------------------------------
// Two cases found by these tests and fixed: a periodic checkpoint due at the step the
// confinement converges, and --resume on a finished run.

namespace {

// A periodic checkpoint that falls due at the step at which the confinement converges is
// not written (the confinement's action has stopped the loop): written there, it would
// hold a recorder still in the confinement, whose burst has ended, and a resumed run
// would wait for that burst's end forever. The case with its checkpoint interval set to
// the confinement's length (the intervals are not part of the case: the results are the
// reference's), run to its end with its checkpoint messages on stderr: none at the
// confinement's last step, and the results are the reference's.
// `next_phase_steps`: whether the phase after the confinement advances the step count (the
// hydrofrac injection); the permeability test's fluid-only phase does not, so a
// checkpoint there carries the confinement's last step number, legitimately.
void no_checkpoint_at_the_last_confinement_step(const Reference& ref, bool next_phase_steps) {
    const std::int64_t last = ref.step_of("confinement_steps");
    ASSERT_GT(last, 0);
    std::string text = read(ref.case_file);
    const std::string interval = "[checkpoint]\ninterval_steps = 1200\n";
    ASSERT_NE(text.find(interval), std::string::npos);
    text.replace(text.find(interval), interval.size(),
                 "[checkpoint]\ninterval_steps = " + std::to_string(last) + "\n");
    const fs::path case_file = ref.dir / "last-confinement-step.toml";
    write(case_file, text);
    ASSERT_EQ(case_fingerprint(load_case_file(case_file.string())), ref.fingerprint);

    const fs::path out = ref.dir / "last-confinement-step";
    const Finished run =
        run_to_end(run_arguments(case_file, out, false), ref.dir / "last-confinement-step.log",
                   {"HFDEM_PYTHON=/bin/false"});
    ASSERT_EQ(run.exit_code, 0) << run.output;
    EXPECT_NE(run.output.find("checkpoint at step "), std::string::npos) << run.output;
    if (next_phase_steps) {
        EXPECT_EQ(run.output.find("checkpoint at step " + std::to_string(last) + ":"),
                  std::string::npos)
            << run.output;
    }
    expect_same_results(out, ref.out, ref.fingerprint,
                        ref.name + " with a checkpoint due at the confinement's last step");
}

} // namespace

TEST_F(HydrofracResume, NoCheckpointAtTheStepTheConfinementConverges) {
    no_checkpoint_at_the_last_confinement_step(ref_, true);
}

TEST_F(PermeabilityResume, NoCheckpointAtTheStepTheConfinementConverges) {
    no_checkpoint_at_the_last_confinement_step(ref_, false);
}

// --resume on a finished run takes the last snapshot again ("final" of the hydrofrac run,
// "steady" of the permeability test) from the engine restored from the checkpoint: the
// fluid forces of its last step are part of the state, so the snapshot is the same.
TEST_F(HydrofracResume, ResumingTheFinishedRunReproducesItsResults) {
    const fs::path out = ref_.dir / "finished";
    fs::copy(ref_.out, out, fs::copy_options::recursive);
    const Finished again =
        run_to_end(with(run_arguments(ref_.case_file, out), "--resume"), ref_.dir / "finished.log");
    ASSERT_EQ(again.exit_code, 0) << again.output;
    EXPECT_EQ(resumed_step(again.output), ref_.steps()) << again.output;
    expect_same_results(out, ref_.out, ref_.fingerprint, "the finished run resumed");
}

// The stop criteria are outside the case's fingerprint (docs/long-runs.md): a run that
// ended on an earlier max_time_s, resumed with the reference's case, continues from its
// last interval's end to the reference's results, as if it had never stopped.
TEST_F(HydrofracResume, AFinishedRunResumedWithALaterStopContinuesToTheLaterResults) {
    std::string text = hydrofrac_case;
    const std::string from = "max_time_s = 0.004\n";
    text.replace(text.find(from), from.size(), "max_time_s = 0.002\n");
    const fs::path earlier_case = ref_.dir / "earlier-stop.toml";
    write(earlier_case, text);
    ASSERT_EQ(case_fingerprint(load_case_file(earlier_case.string())), ref_.fingerprint);
    const fs::path out = ref_.dir / "later-stop";
    const Finished earlier =
        run_to_end(run_arguments(earlier_case, out), ref_.dir / "earlier-stop.log");
    ASSERT_EQ(earlier.exit_code, 0) << earlier.output;
    const auto stopped = nlohmann::json::parse(read(out / "summary.json"));
    ASSERT_EQ(stopped["stop_reason"], "injection.max_time_s reached");
    ASSERT_LT(stopped["steps"].get<std::int64_t>(), ref_.steps() - 1000);

    const Finished later = run_to_end(with(run_arguments(ref_.case_file, out), "--resume"),
                                      ref_.dir / "later-stop.log");
    ASSERT_EQ(later.exit_code, 0) << later.output;
    EXPECT_EQ(resumed_step(later.output), stopped["steps"].get<std::int64_t>()) << later.output;
    EXPECT_NE(later.output.find("it continues"), std::string::npos) << later.output;
    expect_same_results(out, ref_.out, ref_.fingerprint, "the run resumed with a later stop");
}

TEST_F(PermeabilityResume, ResumingTheFinishedTestReproducesItsResults) {
    const fs::path out = ref_.dir / "finished";
    fs::copy(ref_.out, out, fs::copy_options::recursive);
    const Finished again =
        run_to_end(with(run_arguments(ref_.case_file, out), "--resume"), ref_.dir / "finished.log");
    ASSERT_EQ(again.exit_code, 0) << again.output;
    EXPECT_EQ(resumed_step(again.output), ref_.steps()) << again.output;
    expect_same_results(out, ref_.out, ref_.fingerprint, "the finished test resumed");
}
