#!/usr/bin/env bash
# Installs every Debian 12 package slosh needs to build, test, plot and render.
# Safe to run again: apt-get skips what is already installed. Needs root (or sudo).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev            # dense/sparse linear algebra, CG/BiCGSTAB
  libembree-dev            # Embree 3 closest-point queries
  libassimp-dev            # mesh import (STL, OBJ, PLY, ...)
  libhdf5-dev              # frame output
  libosmesa6-dev           # off-screen OpenGL for frames
  libpng-dev               # PNG frames
  libjpeg62-turbo-dev      # JPEG footage frames (slosh render --footage)
  catch2                   # Catch2 v2 unit tests
  libcli11-dev             # command line
  libtoml11-dev            # scene files
  libfmt-dev               # formatting (GCC 12 has no std::format)
  libbenchmark-dev         # micro-benchmarks
  clang libclang-rt-14-dev libomp-14-dev   # the libFuzzer target on mesh import (tests/fuzz/run_fuzz.sh)
  python3-matplotlib python3-h5py python3-numpy   # plots and reports (/usr/bin/python3)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
