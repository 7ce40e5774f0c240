#!/usr/bin/env bash
# Installs the Debian packages skymbd needs (build, tests, benchmarks, the Simbody reference in
# validation/, `make paper`: gnuplot and python3-yaml;
# skymbd plot: gnuplot; the animation's browser test: chromium and chromium-driver; the spatial
# animation page: libjs-three (three.js, embedded in the page at build time); the Python
# module: python3-dev, pybind11-dev, its tests python3-pytest and python3-pandas; HDF5 results:
# libhdf5-dev, and python3-h5py for their test through h5py; skymbd sweep under mpirun:
# libopenmpi-dev, openmpi-bin); a no-op when present.
set -euo pipefail
pkgs=(cmake g++ make libeigen3-dev libyaml-cpp-dev libcli11-dev libgtest-dev libbenchmark-dev
      libsuitesparse-dev libboost-graph-dev libmetis-dev python3-numpy
      libsimbody-dev gnuplot-nox python3-yaml libmuparser-dev libginac-dev
      clang-14 libfuzzer-14-dev libclang-rt-14-dev libomp-14-dev libsundials-dev
      libpng-dev chromium chromium-driver python3-pil libjs-three libhdf5-dev python3-h5py
      python3-dev pybind11-dev python3-pytest python3-pandas
      libopenmpi-dev openmpi-bin)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
