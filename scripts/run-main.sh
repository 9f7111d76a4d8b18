#!/usr/bin/env bash
# Builds hfdem (Release) and runs the quickstart case (examples/quickstart.toml, a small
# hydraulic-fracturing test) into out/quickstart.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$(nproc)" --target hfdem
# The Python module too (import hfdem; docs/python.md), when pybind11 is there.
if cmake --build build --target help | grep -q hfdem_python; then
    cmake --build build -j "$(nproc)" --target hfdem_python
    scripts/install-python-module.sh
fi
./build/hfdem run examples/quickstart.toml --out out/quickstart --overwrite --threads "$(nproc)"
