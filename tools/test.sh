#!/usr/bin/env bash
# The whole test suite: install what is missing, build, run every test (unit, validation, CLI).
set -euo pipefail
cd "$(dirname "$0")/.."
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-passive}"
bash tools/install-deps.sh
cmake --preset release > /dev/null
cmake --build --preset release
ctest --preset release
