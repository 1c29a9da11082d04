#!/usr/bin/env bash
# The main job: install what is missing, build, run the default scenario (the paper's 2D
# 90-degree hydrostatic tank), and write its run folder and a pressure plot to runs/default/.
set -euo pipefail
cd "$(dirname "$0")/.."
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-passive}"  # spinning threads are slow on shared cores
bash tools/install-deps.sh
cmake --preset release > /dev/null
cmake --build --preset release
./build/release/slosh run scenarios/hydrostatic-90-2d.toml --out runs/default "$@"
/usr/bin/python3 tools/plot_probes.py runs/default
echo "main job: output in runs/default (frames.h5 + frames.xdmf for ParaView, probes.csv, summary.json, bottom_centre.png)"
