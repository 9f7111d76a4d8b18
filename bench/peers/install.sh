#!/usr/bin/env bash
# Installs the peer DEM codes of the side-by-side benchmark from Debian 12's packages:
# LAMMPS (`lammps`), ESyS-Particle (`esys-particle`), YADE (`yade`) and the MPI
# launcher they need (`openmpi-bin`). Run as root. Idempotent: packages already
# installed are skipped. Not part of .ci/run: YADE alone is about 2 GiB installed.
# Usage: install.sh [package ...]   (default: all of them)
set -euo pipefail
if [ "$(id -u)" -ne 0 ]; then
    echo "install.sh: run as root (apt-get install)" >&2
    exit 1
fi
packages=("$@")
if [ ${#packages[@]} -eq 0 ]; then
    packages=(openmpi-bin lammps esys-particle yade)
fi
missing=()
for p in "${packages[@]}"; do
    if dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        echo "install.sh: $p already installed" >&2
    else
        missing+=("$p")
    fi
done
if [ ${#missing[@]} -eq 0 ]; then
    exit 0
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
apt-get install -y -q --no-install-recommends "${missing[@]}"
