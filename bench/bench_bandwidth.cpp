// How fast this machine streams memory, to place the time step against it
// (docs/performance.md, "A lower bound for the mechanics step"): a streaming
// read-modify-write pass, x[k] = 0.5 x[k] + y[k] (vectorised; a read-only sum is held
// back by the adds' latency without reassociation, so it would time the adder), over
// working sets from 16 KiB (L1) to 256 MiB (DRAM), on 1 and 2 threads, best of the
// repeats. One line per size and thread count:
//   {"benchmark": "bandwidth", "threads": T, "bytes": B, "gb_s": ...}
// (B the size of x and y together; GB = 1e9 bytes, counting bytes read and written)
// Usage: bench_bandwidth [max MiB (256)] [repeats (5)]
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>
#include <omp.h>
#include <vector>

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

} // namespace

int main(int argc, char** argv) {
    const std::size_t max_mib = argc > 1 ? static_cast<std::size_t>(std::atoll(argv[1])) : 256;
    const int repeats = argc > 2 ? std::atoi(argv[2]) : 5;
    volatile double sink = 0.0; // the passes' results are used: they cannot be dropped
    for (int threads : {1, 2}) {
        omp_set_num_threads(threads);
        for (std::size_t bytes = 16 * 1024; bytes <= max_mib * 1024 * 1024; bytes *= 4) {
            const std::size_t n = bytes / (2 * sizeof(double)); // x and y together: `bytes`
            std::vector<double> x(n, 1.0), y(n, 0.5);
            // Enough passes for about 0.2 GB of traffic per timing.
            const std::size_t passes = std::max<std::size_t>(1, 200'000'000 / bytes);
            double best = 1e30;
            for (int r = 0; r < repeats; ++r) {
                // One parallel region for all passes, each thread on its own fixed part
                // with no barrier between passes: no fork or barrier cost in the timing.
                const auto start = std::chrono::steady_clock::now();
#pragma omp parallel
                for (std::size_t p = 0; p < passes; ++p) {
#pragma omp for schedule(static) nowait
                    for (std::int64_t k = 0; k < static_cast<std::int64_t>(n); ++k) {
                        const auto q = static_cast<std::size_t>(k);
                        x[q] = 0.5 * x[q] + y[q];
                    }
                }
                best = std::min(best, seconds_since(start));
                sink = sink + x[n / 2];
            }
            const double traffic = static_cast<double>(bytes) * static_cast<double>(passes);
            nlohmann::ordered_json line;
            line["benchmark"] = "bandwidth";
            line["threads"] = threads;
            line["bytes"] = bytes;
            // x read and written, y read: 1.5 times the working set per pass.
            line["gb_s"] = 1.5 * traffic / best / 1e9;
            std::cout << line.dump() << std::endl;
        }
    }
    return sink == 12345.0 ? 1 : 0;
}
