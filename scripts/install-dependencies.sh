#!/usr/bin/env bash
# Installs everything hfdem needs to build, test and plot, from Debian 12 packages.
# Run as root on a fresh machine.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
packages=(
    build-essential cmake git
    libtomlplusplus-dev libcli11-dev libfmt-dev libeigen3-dev nlohmann-json3-dev
    libgtest-dev libgmock-dev libbenchmark-dev zlib1g-dev
    clang clang-format libclang-rt-14-dev libomp-14-dev
    python3 python3-matplotlib python3-numpy python3-dev pybind11-dev python3-pytest
    openmpi-bin libopenmpi-dev
    python3-vtk9 # the test tier that reads the snapshot files back with VTK's own readers
)
missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
