#!/usr/bin/env bash
# Builds hfdem and runs the test suite: the Release build (unit + validation tiers)
# and the AddressSanitizer + UBSan build of the unit tier.
set -euo pipefail
cd "$(dirname "$0")/.."
export OMP_WAIT_POLICY=PASSIVE # tests run side by side on few cores: idle threads must sleep, not spin
jobs=$(nproc)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$jobs"
ctest --test-dir build --output-on-failure -j "$jobs" -L 'unit|validation'
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DHFDEM_SANITIZE=ON -DHFDEM_BUILD_BENCH=OFF >/dev/null
cmake --build build-asan -j "$jobs" --target hfdem_unit_tests hfdem
ctest --test-dir build-asan --output-on-failure -j "$jobs" -L unit
