#!/usr/bin/env bash
# Installs the Debian packages agglofit builds with, when any is missing (needs root or sudo).
set -euo pipefail
packages=(g++ cmake make libeigen3-dev libnlopt-cxx-dev libceres-dev nlohmann-json3-dev libgtest-dev libcli11-dev gnuplot-nox
          python3-dev pybind11-dev python3-pybind11 python3-numpy python3-pytest  # the Python module and its tests
          libopenmpi-dev openmpi-bin  # the evaluation farm over MPI (mpirun)
          chromium)  # chromium: the report.html test renders the page headless
# The fuzz targets (scripts/fuzz.sh): clang, its libFuzzer and sanitizer runtimes, its OpenMP.
packages+=(clang libclang-rt-14-dev libomp-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}" >&2
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
