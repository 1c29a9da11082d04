#!/usr/bin/env bash
# The main job: install what is missing, build, run the default scenario (a 2D tank surged below
# resonance, scenarios/sloshing-surge-2d.toml, about 4 min on 2 cores), and write its run folder,
# its PNG frames (runs/default/render/) and plots of its probes to runs/default/.
set -euo pipefail
cd "$(dirname "$0")/.."
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-passive}"  # spinning threads are slow on shared cores
bash tools/install-deps.sh
cmake --preset release > /dev/null
cmake --build --preset release
./build/release/slosh run scenarios/sloshing-surge-2d.toml --out runs/default "$@"
./build/release/slosh render runs/default
/usr/bin/python3 tools/plot_probes.py runs/default
echo "main job: output in runs/default (frames.h5 + frames.xdmf for ParaView, probes.csv, summary.json, render/*.png frames, one plot per probe)"
