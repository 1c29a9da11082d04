#!/usr/bin/env bash
# frames.xdmf as ParaView itself reads it (tests/cli/paraview_open.py), for a 3D surge tank and a
# 2D rolling tank (triangles and segments, both moving). Needs ParaView's pvbatch (Debian's
# paraview and python3-paraview, not installed by tools/install-deps.sh: 440 MB for one check);
# without it the test reports itself skipped (exit 77). tests/cli/run_contract.sh checks the same
# index against frames.h5 without ParaView.
set -eu -o pipefail
slosh=$1
root=$(cd "$(dirname "$0")/../.." && pwd)
if ! command -v pvbatch > /dev/null; then
  echo "skip: no pvbatch (apt-get install paraview python3-paraview to run this check)"; exit 77
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for scene in sloshing-surge-3d sloshing-roll-2d; do
  "$slosh" run "$root/scenarios/$scene.toml" --out "$work/$scene" -q --set simulation.l0=0.05 \
    --set simulation.end_time=1.0 --set output.frame_interval=0.05
  pvbatch "$root/tests/cli/paraview_open.py" "$work/$scene" > "$work/out" 2> "$work/err" && [ "$(grep -c '^ok' "$work/out")" -eq 3 ] \
    || { cat "$work/out"; grep -v '0x' "$work/err" | tail -20; echo "FAIL: ParaView did not read $scene's frames.xdmf as frames.h5 holds it"; exit 1; }
  grep '^ok' "$work/out"
done
