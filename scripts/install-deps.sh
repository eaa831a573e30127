#!/usr/bin/env bash
# Installs the Debian 12 packages sintertwin needs, and only those that are missing (idempotent).
# Why each one: see README.md, section "Dependencies".
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libeigen3-dev       # dense linear algebra (breakage matrices, fits)
  libsundials-dev     # CVODE: continuous degradation and dynamic flowsheet
  libhdf5-dev         # time series and DEM snapshots readable by h5py / ParaView
  libyaml-cpp-dev     # flowsheet, material and scenario files with line/column marks
  libgtest-dev        # test suite
  libbenchmark-dev    # bench/
  libcli11-dev        # command line of the sintertwin program (header-only)
  libfmt-dev          # number formatting of reports
  libcgal-dev         # geometry preparation: hulls of scans, simplification, wall-mesh checks (header-only)
  libopenmpi-dev openmpi-bin  # the MPI farm of `mpirun sintertwin matrices` (replicates over ranks and nodes)
  paraview python3-paraview  # tests: run.pvd opened by ParaView's own reader (pvbatch)
  python3-h5py        # tests: results.h5 read by h5py, as users read it
)
missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} Debian packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "install-deps: not root and no sudo; please install: ${missing[*]}" >&2; exit 1; fi
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
