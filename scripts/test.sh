#!/usr/bin/env bash
# Builds hfdem and runs the test suite: the Release build (unit + validation +
# regression tiers, then the Python module's pytest tier), the AddressSanitizer + UBSan build of the unit tier, and a bounded
# run of the case-loader fuzzer.
set -euo pipefail
cd "$(dirname "$0")/.."
export OMP_WAIT_POLICY=PASSIVE # tests run side by side on few cores: idle threads must sleep, not spin
jobs=$(nproc)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$jobs"
scripts/install-python-module.sh
ctest --test-dir build --output-on-failure -j "$jobs" -L 'unit|validation|regression'
# The Python module's tests (tests/python, pytest): its API against the program's runs.
if ls build/python/hfdem/_hfdem*.so >/dev/null 2>&1; then
    (cd tests/python && /usr/bin/python3 -m pytest -q)
fi
# The benchmarks for a few steps each: a smoke test (no timing is checked).
bench/run --smoke
bench/peers/run --smoke >/dev/null # the peer comparison's script, hfdem's part only
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DHFDEM_SANITIZE=ON -DHFDEM_BUILD_BENCH=OFF \
    -DHFDEM_BUILD_PYTHON=OFF >/dev/null
cmake --build build-asan -j "$jobs" --target hfdem_unit_tests hfdem
ctest --test-dir build-asan --output-on-failure -j "$jobs" -L unit
# The libFuzzer target of the case-file loader (clang; tests/fuzz), run for a bounded
# time from the seed corpus. A crash, a sanitizer report, a leak, an input slower than
# -timeout or over -rss_limit_mb fails the script; the input is in build-fuzz/artifacts.
fuzz_seconds=${HFDEM_FUZZ_SECONDS:-60}
CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHFDEM_BUILD_FUZZ=ON \
    -DHFDEM_BUILD_TESTS=OFF -DHFDEM_BUILD_BENCH=OFF -DHFDEM_BUILD_PYTHON=OFF >/dev/null
cmake --build build-fuzz -j "$jobs" --target hfdem_fuzz_case_loader
mkdir -p build-fuzz/corpus build-fuzz/artifacts
if ! build-fuzz/hfdem_fuzz_case_loader -max_total_time="$fuzz_seconds" -timeout=5 \
    -rss_limit_mb=2048 -dict=tests/fuzz/case.dict -artifact_prefix=build-fuzz/artifacts/ \
    -print_final_stats=1 build-fuzz/corpus tests/fuzz/corpus 2>build-fuzz/fuzz.log; then
    tail -n 60 build-fuzz/fuzz.log
    echo "fuzz_case_loader: finding above; the input is in build-fuzz/artifacts/" >&2
    exit 1
fi
grep -E '^(Done|stat::number_of_executed_units)' build-fuzz/fuzz.log
