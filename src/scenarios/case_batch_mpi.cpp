// The batch over MPI ranks (case_batch_mpi.hpp). The only file that includes <mpi.h>.
//
// Rank 0's main thread answers the other ranks (MPI is called from it alone:
// MPI_THREAD_FUNNELED); a second thread of rank 0 runs rank 0's own cases and calls no
// MPI. Every rank starts its cases as child processes by fork + exec of `hfdem run`
// (case_batch.cpp), which OpenMPI allows: the child execs at once and never touches
// MPI.
#include "scenarios/case_batch_mpi.hpp"

#include "scenarios/case_order.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <fmt/format.h>
#include <iostream>
#include <mpi.h>
#include <mutex>
#include <optional>
#include <sched.h>
#include <thread>

namespace hfdem {

namespace {

constexpr int tag_request = 1;    // rank -> 0: how its last case went, and "give me one"
constexpr int tag_assignment = 2; // 0 -> rank: a case's index into the list, or no_case
constexpr int no_case = -1;
// How long rank 0 sleeps between looks for a request: it must not spin on a core that
// a case's threads need (a blocking MPI_Recv busy-waits in OpenMPI).
constexpr auto poll_interval = std::chrono::milliseconds(20);
// The exit code of a rank that cannot go on (apps/hfdem.cpp: a run error).
constexpr int exit_run_error = 3;

// A BatchOutcome as the message of a request.
struct OutcomeMessage {
    int values[4] = {0, 0, 0, 0};
    static OutcomeMessage of(const BatchOutcome& o) {
        return {{o.started, o.skipped, o.failed, o.stop_signal}};
    }
    void add_to(BatchOutcome& sum) const {
        sum.started += values[0];
        sum.skipped += values[1];
        sum.failed += values[2];
        if (sum.stop_signal == 0)
            sum.stop_signal = values[3];
    }
};

int cpus_bound_to() {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (::sched_getaffinity(0, sizeof set, &set) != 0)
        return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    return std::max(1, CPU_COUNT(&set));
}

// The ranks on this rank's node.
int ranks_on_node() {
    MPI_Comm node;
    MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
    int size = 1;
    MPI_Comm_size(node, &size);
    MPI_Comm_free(&node);
    return size;
}

int default_threads(int cpus) {
    const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    return std::max(1, std::min(cpus, hardware / ranks_on_node()));
}

// The cases of rank 0's list in the order it hands them out, and the sum of what the
// ranks reported. Shared by rank 0's two threads.
class Dispatcher {
  public:
    Dispatcher(const std::vector<BatchCase>& cases, std::function<int()> stop_signal)
        : stop_signal_(std::move(stop_signal)) {
        const std::vector<BatchCase> ordered = longest_expected_first(cases);
        for (const BatchCase& c : ordered)
            for (std::size_t k = 0; k < cases.size(); ++k)
                if (cases[k].name == c.name)
                    order_.push_back(static_cast<int>(k));
    }

    // The next case's index, or no_case once all are out or a stop was asked for.
    int take() {
        const std::lock_guard lock(mutex_);
        if (outcome_.stop_signal == 0 && stop_signal_)
            outcome_.stop_signal = stop_signal_();
        if (outcome_.stop_signal != 0 || next_ == order_.size())
            return no_case;
        return order_[next_++];
    }

    void add(const OutcomeMessage& report) {
        const std::lock_guard lock(mutex_);
        report.add_to(outcome_);
    }

    BatchOutcome outcome() {
        const std::lock_guard lock(mutex_);
        return outcome_;
    }

  private:
    std::function<int()> stop_signal_;
    std::vector<int> order_;
    std::size_t next_ = 0;
    BatchOutcome outcome_;
    std::mutex mutex_;
};

BatchOutcome run_one_case(const std::vector<BatchCase>& cases, int index,
                          const BatchOptions& options) {
    return run_case_batch({cases[static_cast<std::size_t>(index)]}, options);
}

// Rank 0: answers the other ranks until each has been told there is nothing more, while
// its own thread runs cases from the same list.
BatchOutcome dispatch(const std::vector<BatchCase>& cases, const BatchOptions& options, int ranks,
                      bool run_cases_here) {
    Dispatcher dispatcher(cases, options.stop_signal);
    std::atomic<bool> local_failed{false};
    std::exception_ptr local_error;
    std::thread local;
    if (run_cases_here)
        local = std::thread([&] {
            try {
                for (int index = dispatcher.take(); index != no_case; index = dispatcher.take())
                    dispatcher.add(OutcomeMessage::of(run_one_case(cases, index, options)));
            } catch (...) {
                local_error = std::current_exception();
                local_failed = true;
            }
        });
    int dismissed = 0;
    while (dismissed < ranks - 1 && !local_failed) {
        int waiting = 0;
        MPI_Status status;
        MPI_Iprobe(MPI_ANY_SOURCE, tag_request, MPI_COMM_WORLD, &waiting, &status);
        if (!waiting) {
            std::this_thread::sleep_for(poll_interval);
            continue;
        }
        OutcomeMessage report;
        MPI_Recv(report.values, 4, MPI_INT, status.MPI_SOURCE, tag_request, MPI_COMM_WORLD,
                 MPI_STATUS_IGNORE);
        dispatcher.add(report);
        int assignment = dispatcher.take();
        MPI_Send(&assignment, 1, MPI_INT, status.MPI_SOURCE, tag_assignment, MPI_COMM_WORLD);
        if (assignment == no_case)
            ++dismissed;
    }
    if (local.joinable())
        local.join();
    if (local_error)
        std::rethrow_exception(local_error);
    return dispatcher.outcome();
}

// A rank other than 0: asks for a case, runs it, reports, until told there is none.
void work(const std::vector<BatchCase>& cases, const BatchOptions& options) {
    OutcomeMessage report;
    for (;;) {
        MPI_Send(report.values, 4, MPI_INT, 0, tag_request, MPI_COMM_WORLD);
        int assignment = no_case;
        MPI_Recv(&assignment, 1, MPI_INT, 0, tag_assignment, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        if (assignment == no_case)
            return;
        report = OutcomeMessage::of(run_one_case(cases, assignment, options));
    }
}

} // namespace

bool mpi_batch_available() {
    return true;
}

MpiBatchOutcome run_case_batch_mpi(const std::vector<BatchCase>& cases, BatchOptions options) {
    int provided = MPI_THREAD_SINGLE;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    int rank = 0, ranks = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    MpiBatchOutcome result;
    result.is_rank_zero = rank == 0;
    try {
        const int cpus = cpus_bound_to();
        if (options.threads <= 0)
            options.threads = default_threads(cpus);
        else if (options.threads > cpus)
            std::cerr << fmt::format(
                "hfdem: cases: warning: rank {} is bound to {} CPU(s), fewer than --threads {}: "
                "its cases' threads share them (start mpirun with --bind-to none, or "
                "--map-by slot:PE={})\n",
                rank, cpus, options.threads, options.threads);
        options.jobs = 1;
        if (ranks > 1)
            options.progress_tag = fmt::format("[cases rank {}]", rank);
        if (rank == 0)
            // Rank 0 runs cases too, unless MPI cannot have a second thread beside the one
            // that answers (then it only answers; with one rank it runs them in this thread).
            result.outcome = ranks == 1
                                 ? run_case_batch(longest_expected_first(cases), options)
                                 : dispatch(cases, options, ranks, provided >= MPI_THREAD_FUNNELED);
        else
            work(cases, options);
    } catch (const std::exception& e) {
        // One rank that cannot go on ends the job: the others would wait for it forever.
        std::cerr << fmt::format("hfdem: cases: rank {}: {}\n", rank, e.what());
        MPI_Abort(MPI_COMM_WORLD, exit_run_error);
    }
    MPI_Finalize();
    return result;
}

} // namespace hfdem
