// `mpirun -n K hfdem cases --mpi` (scenarios/case_batch_mpi.hpp): three tiny cases over
// three ranks end with the serial batch's summaries (but for the session's keys), result
// files and table (but for the wall time); a batch stopped by SIGTERM to mpirun once its
// first case is finished, run again, skips that case and resumes the interrupted one
// from its checkpoint, to the results of an uninterrupted run. Skipped when the program
// was built without MPI. mpirun runs as root too (CI): the two variables that allow it
// are set for every run, and change nothing for a normal user.

#include "../support/run_hfdem.hpp"
#include "../support/scratch_directory.hpp"
#include "../support/text_files.hpp"
#include "../support/tiny_cases.hpp"
#include "../support/untimed_summary.hpp"
#include "scenarios/case_batch.hpp"

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <optional>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;
using hfdem::test::Outcome;
using hfdem::test::read;
using hfdem::test::run_hfdem;
using hfdem::test::tiny_batch_case;
using hfdem::test::untimed_summary;
using hfdem::test::write;

namespace {

// The environment of every run: no figures (the children's plots fail at once, a warning
// in run.log) and mpirun allowed as root.
const std::string environment = "env HFDEM_PYTHON=/bin/false OMPI_ALLOW_RUN_AS_ROOT=1 "
                                "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 ";

#ifdef HFDEM_MPIEXEC
// `mpirun -n RANKS hfdem ARGUMENTS` as a shell command: more ranks than cores allowed,
// no binding (each rank's case has its own thread).
std::string mpirun(int ranks, const std::string& arguments) {
    return environment + HFDEM_MPIEXEC + std::string(" -n ") + std::to_string(ranks) +
           " --oversubscribe --bind-to none " + HFDEM_BINARY + " " + arguments;
}
#endif

Outcome run_shell(const std::string& command) {
    FILE* pipe = popen((command + " 2>&1").c_str(), "r");
    std::string output;
    char buffer[4096];
    while (std::fgets(buffer, sizeof buffer, pipe))
        output += buffer;
    const int status = pclose(pipe);
    return {WEXITSTATUS(status), output};
}

// comparison.csv without its wall_time_s column.
std::vector<std::string> untimed_table(const fs::path& out) {
    std::vector<std::string> rows;
    std::stringstream s(read(out / "comparison.csv"));
    std::string line;
    std::size_t column = std::string::npos;
    while (std::getline(s, line)) {
        std::vector<std::string> cells;
        std::stringstream cs(line);
        std::string cell;
        while (std::getline(cs, cell, ','))
            cells.push_back(cell);
        if (column == std::string::npos)
            for (std::size_t k = 0; k < cells.size(); ++k)
                if (cells[k] == "wall_time_s")
                    column = k;
        if (column < cells.size())
            cells.erase(cells.begin() + static_cast<std::ptrdiff_t>(column));
        std::string row;
        for (const std::string& c : cells)
            row += c + ",";
        rows.push_back(row);
    }
    return rows;
}

// The same results in two run directories: the summary but for the session's keys, and
// the time series and the crack catalogue byte for byte.
void expect_same_case(const fs::path& a, const fs::path& b) {
    EXPECT_EQ(untimed_summary(a), untimed_summary(b)) << a << " vs " << b;
    for (const char* file : {"timeseries.csv", "cracks.csv", "particles.csv"})
        EXPECT_EQ(read(a / file), read(b / file)) << file << ": " << a << " vs " << b;
}

// `command` started by the shell in the background (exec'd, so its pid is the command's),
// its stdout and stderr in `log`.
class Background {
  public:
    Background(const std::string& command, const fs::path& log) : log_(log) {
        pid_ = ::fork();
        if (pid_ == 0) {
            const std::string line = "exec " + command + " >" + log.string() + " 2>&1";
            ::execl("/bin/sh", "sh", "-c", line.c_str(), static_cast<char*>(nullptr));
            ::_exit(127);
        }
    }
    ~Background() {
        if (!exit_code_) {
            ::kill(pid_, SIGKILL);
            wait();
        }
    }
    Background(const Background&) = delete;
    Background& operator=(const Background&) = delete;
    void signal(int number) const { ::kill(pid_, number); }
    int wait() {
        if (!exit_code_) {
            int status = 0;
            ::waitpid(pid_, &status, 0);
            exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        }
        return *exit_code_;
    }
    bool running() {
        if (exit_code_)
            return false;
        int status = 0;
        if (::waitpid(pid_, &status, WNOHANG) != pid_)
            return true;
        exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        return false;
    }
    std::string output() const { return read(log_); }

  private:
    fs::path log_;
    pid_t pid_ = -1;
    std::optional<int> exit_code_;
};

// Waits up to `seconds` for `done`; false on time-out.
template <class Done> bool wait_until(Done done, double seconds = 120.0) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (!done()) {
        if (std::chrono::steady_clock::now() > deadline)
            return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return true;
}

} // namespace

TEST(CaseBatchMpi, ThreeRanksGiveTheSerialBatchsResults) {
#ifndef HFDEM_MPIEXEC
    GTEST_SKIP() << "hfdem built without MPI (HFDEM_MPI, docs/long-runs.md)";
#else
    const fs::path dir = hfdem::test::scratch_directory("case-batch-mpi", "same");
    // Three cases, one of them with the viscous fluid (handed out first).
    write(dir / "cases" / "tiny-1.toml", tiny_batch_case(1, 24.0, "max_time_s = 0.001\n"));
    write(dir / "cases" / "tiny-2.toml", tiny_batch_case(2, 24.0, "max_time_s = 0.001\n"));
    write(dir / "cases" / "tiny-3.toml",
          tiny_batch_case(3, 24.0, "max_time_s = 0.001\n", "viscosity_pa_s = 0.01\n"));
    const std::string batch = "cases --cases-dir " + (dir / "cases").string() + " --threads 1";
    const Outcome serial =
        run_shell(environment + HFDEM_BINARY + " " + batch + " --out " + (dir / "serial").string());
    ASSERT_EQ(serial.exit_code, 0) << serial.output;
    const Outcome mpi = run_shell(mpirun(3, batch + " --mpi --out " + (dir / "mpi").string()));
    ASSERT_EQ(mpi.exit_code, 0) << mpi.output;

    for (const char* name : {"tiny-1", "tiny-2", "tiny-3"}) {
        SCOPED_TRACE(name);
        EXPECT_TRUE(hfdem::case_finished(dir / "mpi" / name));
        expect_same_case(dir / "mpi" / name, dir / "serial" / name);
        EXPECT_TRUE(fs::exists(dir / "mpi" / name / "run.log"));
        const auto record = nlohmann::json::parse(read(dir / "mpi" / name / "batch.json"));
        EXPECT_EQ(record["exit_code"], 0);
        EXPECT_EQ(record["threads"], 1);
        EXPECT_NE(mpi.output.find(std::string("] ") + name + ": started, log in"),
                  std::string::npos)
            << mpi.output;
    }
    EXPECT_NE(mpi.output.find("[cases rank "), std::string::npos) << mpi.output;
    EXPECT_EQ(untimed_table(dir / "mpi"), untimed_table(dir / "serial"));
    // The table once, by rank 0, on stdout too.
    std::size_t tables = 0;
    for (std::size_t at = mpi.output.find("# Comparison of the cases"); at != std::string::npos;
         at = mpi.output.find("# Comparison of the cases", at + 1))
        ++tables;
    EXPECT_EQ(tables, 1u) << mpi.output;

    // With one rank, and --only, the same batch runs in rank 0 alone.
    const Outcome one =
        run_shell(mpirun(1, batch + " --mpi --only tiny-2 --out " + (dir / "one-rank").string()));
    ASSERT_EQ(one.exit_code, 0) << one.output;
    expect_same_case(dir / "one-rank" / "tiny-2", dir / "serial" / "tiny-2");
    EXPECT_FALSE(fs::exists(dir / "one-rank" / "tiny-1"));
    // A rerun skips every case.
    const Outcome again = run_shell(mpirun(3, batch + " --mpi --out " + (dir / "mpi").string()));
    ASSERT_EQ(again.exit_code, 0) << again.output;
    for (const char* name : {"tiny-1", "tiny-2", "tiny-3"})
        EXPECT_NE(again.output.find(std::string(name) + ": finished before, skipped"),
                  std::string::npos)
            << again.output;
#endif
}

// hfdem sweep --mpi: the study's cases over two ranks end with the serial sweep's
// results and table.
TEST(CaseBatchMpi, ASweepOverTwoRanksGivesTheSerialSweepsResults) {
#ifndef HFDEM_MPIEXEC
    GTEST_SKIP() << "hfdem built without MPI (HFDEM_MPI, docs/long-runs.md)";
#else
    const fs::path dir = hfdem::test::scratch_directory("case-batch-mpi", "sweep");
    write(dir / "tiny.toml", tiny_batch_case(4, 24.0, "max_time_s = 0.001\n"));
    const std::string sweep = "sweep " + (dir / "tiny.toml").string() +
                              " --vary fluid.viscosity_pa_s=0.0001,0.01 --threads 1 --quiet";
    const Outcome serial =
        run_shell(environment + HFDEM_BINARY + " " + sweep + " --out " + (dir / "serial").string());
    ASSERT_EQ(serial.exit_code, 0) << serial.output;
    const Outcome mpi = run_shell(mpirun(2, sweep + " --mpi --out " + (dir / "mpi").string()));
    ASSERT_EQ(mpi.exit_code, 0) << mpi.output;
    std::size_t cases = 0;
    for (const auto& entry : fs::directory_iterator(dir / "serial" / "cases")) {
        const std::string name = entry.path().stem().string();
        SCOPED_TRACE(name);
        ++cases;
        EXPECT_EQ(read(dir / "mpi" / "cases" / (name + ".toml")), read(entry.path()));
        EXPECT_TRUE(hfdem::case_finished(dir / "mpi" / name));
        expect_same_case(dir / "mpi" / name, dir / "serial" / name);
    }
    EXPECT_EQ(cases, 2u);
    EXPECT_EQ(untimed_table(dir / "mpi"), untimed_table(dir / "serial"));
    // --jobs belongs to the serial batch.
    const Outcome both = run_shell(environment + HFDEM_BINARY + " " + sweep +
                                   " --mpi --jobs 2 --out " + (dir / "refused").string());
    EXPECT_NE(both.exit_code, 0);
    EXPECT_NE(both.output.find("--jobs"), std::string::npos) << both.output;
#endif
}

TEST(CaseBatchMpi, AnInterruptedBatchResumesItsUnfinishedCase) {
#ifndef HFDEM_MPIEXEC
    GTEST_SKIP() << "hfdem built without MPI (HFDEM_MPI, docs/long-runs.md)";
#else
    const fs::path dir = hfdem::test::scratch_directory("case-batch-mpi", "resume");
    // "long": 40 x 40 mm and 15 ms of injection with no early stop (about ten times the
    // short case's run), handed out first (more particles); "short" finishes while it runs.
    write(dir / "cases" / "long.toml",
          tiny_batch_case(1, 40.0,
                          "max_time_s = 0.015\nstop_pressure_fraction = 0.0\nstop_at_edge = false\n"
                          "stop_at_fluid_boundary = false\n"));
    write(dir / "cases" / "short.toml", tiny_batch_case(2, 24.0, "max_time_s = 0.001\n"));
    const fs::path out = dir / "out";
    const std::string batch = "cases --mpi --cases-dir " + (dir / "cases").string() +
                              " --threads 1 --out " + out.string();
    {
        Background job(mpirun(2, batch), dir / "first.log");
        ASSERT_TRUE(wait_until([&] {
            return hfdem::case_finished(out / "short") || !job.running();
        })) << job.output();
        ASSERT_TRUE(job.running())
            << "the batch ended before it could be stopped: " << job.output();
        // mpirun passes SIGTERM on to the ranks, which pass it on to their cases; it ends
        // the ranks a moment later, while the case (its own process group) finishes its
        // checkpoint and partial report and says so in its run.log.
        job.signal(SIGTERM);
        EXPECT_NE(job.wait(), 0) << job.output();
        ASSERT_TRUE(wait_until([&] {
            return read(out / "long" / "run.log").find("continue with:") != std::string::npos;
        })) << read(out / "long" / "run.log");
    }
    EXPECT_TRUE(hfdem::case_finished(out / "short"));
    EXPECT_FALSE(hfdem::case_finished(out / "long"));
    ASSERT_TRUE(fs::exists(out / "long" / "checkpoint.bin"));

    const Outcome again = run_shell(mpirun(2, batch));
    ASSERT_EQ(again.exit_code, 0) << again.output;
    EXPECT_NE(again.output.find("short: finished before, skipped"), std::string::npos)
        << again.output;
    EXPECT_NE(again.output.find("long: started (resuming its checkpoint)"), std::string::npos)
        << again.output;
    EXPECT_NE(read(out / "long" / "run.log").find("resuming from"), std::string::npos);
    EXPECT_TRUE(hfdem::case_finished(out / "long"));

    // The resumed case ends as an uninterrupted run of it.
    const Outcome reference =
        run_hfdem("run " + (dir / "cases" / "long.toml").string() + " --threads 1 --quiet " +
                  "--no-plots --out " + (dir / "reference").string());
    ASSERT_EQ(reference.exit_code, 0) << reference.output;
    expect_same_case(out / "long", dir / "reference");
    const auto table = untimed_table(out);
    ASSERT_EQ(table.size(), 3u);
    EXPECT_EQ(table[1].rfind("long,", 0), 0u) << table[1];
    EXPECT_NE(table[1].find(",finished,"), std::string::npos) << table[1];
#endif
}

TEST(CaseBatchMpi, WithoutMpiTheFlagSaysHowToGetIt) {
#ifdef HFDEM_MPIEXEC
    GTEST_SKIP() << "hfdem built with MPI";
#else
    const fs::path dir = hfdem::test::scratch_directory("case-batch-mpi", "missing");
    write(dir / "cases" / "tiny.toml", tiny_batch_case(1));
    const Outcome o = run_hfdem("cases --mpi --cases-dir " + (dir / "cases").string() + " --out " +
                                (dir / "out").string());
    EXPECT_EQ(o.exit_code, 2) << o.output;
    EXPECT_NE(o.output.find("openmpi-bin libopenmpi-dev"), std::string::npos) << o.output;
    EXPECT_FALSE(fs::exists(dir / "out" / "tiny"));
#endif
}
