#!/usr/bin/env bash
# Every hard case at CI size must stay stable: the run completes, no particle is lost, no value is
# NaN, and the pressure stays within physical bounds, 0 <= P <= 20 rho g H. (The impacts here peak
# at a few rho g H; 20 rho g H flags a blow-up, not a pressure peak. H: the scene's water height.)
set -eu
slosh=$1
root=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0
check() {  # scene, water height H (m), --set overrides...
  local scene=$1 height=$2; shift 2
  local args=()
  for s in "$@"; do args+=(--set "$s"); done
  local out="$work/$scene"
  if ! "$slosh" run "$root/scenarios/$scene.toml" --out "$out" -q "${args[@]}" 2> "$work/$scene.err"; then
    echo "FAIL $scene: $(tail -1 "$work/$scene.err")"; fail=1; return
  fi
  if ! /usr/bin/python3 - "$out" "$height" "$scene" <<'PY'
import json, sys
import h5py, numpy as np
out, height, scene = sys.argv[1], float(sys.argv[2]), sys.argv[3]
s = json.load(open(out + "/summary.json"))
assert s["completed"] and s["particles_lost"] == 0, s
bound = 20 * 1000 * 9.81 * height
with h5py.File(out + "/frames.h5", "r") as h:
    pmax = 0.0
    for k in h["frames"]:
        g = h["frames"][k]
        for name in ("position", "velocity", "pressure"):
            assert np.isfinite(g[name][:]).all(), (k, name)
        p = g["pressure"][:]
        assert p.min() >= 0.0 and p.max() <= bound, (k, p.min(), p.max(), bound)
        pmax = max(pmax, float(p.max()))
print(f"ok   {scene}: {s['particles']} particles, {s['steps']} steps, {s['wall_time_s']:.1f} s, "
      f"max P {pmax:.0f} Pa (bound {bound:.0f}), guard {s['guard']}")
PY
  then fail=1; fi
}
check hard-baffle-2d 0.2 simulation.l0=0.01 simulation.end_time=1.0
check hard-wedge-15-2d 0.2 simulation.l0=0.005 simulation.end_time=1.0
check hard-gap-2d 0.15 simulation.end_time=0.5
check dambreak-2d 0.3 simulation.l0=0.02 simulation.end_time=1.0
check hard-mesh-refined-3d 0.16 simulation.l0=0.04 simulation.end_time=0.5
check hard-mesh-coarse-3d 0.16 simulation.l0=0.04 simulation.end_time=0.5

# A pressure probe on the baffle itself sees through its own face once the water has flowed under
# the plate: its reading mixes both sides, and the run says so (a warning naming the probe, and
# summary.json's probes_reading_both_sides). Probes 4 mm off either face (beyond the own-face
# tolerance, l0/4 = 2.5 mm at l0 = 0.01 m) read their own side: they have no own face, and being
# named would mean the run flags probes that are not on a wall at all.
cp "$root/scenarios/hard-baffle-2d.toml" "$work/baffle-probes.toml"
cat >> "$work/baffle-probes.toml" <<'EOF2'
[[probes]]
name = "on_baffle"
position = [0.2, 0.06]
[[probes]]
name = "left_face"
position = [0.196, 0.06]
[[probes]]
name = "right_face"
position = [0.204, 0.06]
EOF2
if ! "$slosh" run "$work/baffle-probes.toml" --out "$work/baffle-probes" -q --set simulation.l0=0.01 --set simulation.end_time=1.0 \
    2> "$work/baffle-probes.err"; then
  echo "FAIL baffle probes: $(tail -1 "$work/baffle-probes.err")"; fail=1
elif ! grep -q "probe 'on_baffle' reads fluid on both sides of the wall face it lies on" "$work/baffle-probes.err"; then
  cat "$work/baffle-probes.err"; echo "FAIL baffle probes: no warning for the probe on the baffle"; fail=1
elif grep -q "probe '\(left\|right\)_face' reads fluid on both sides" "$work/baffle-probes.err"; then
  cat "$work/baffle-probes.err"; echo "FAIL baffle probes: a probe off the baffle was said to read both sides"; fail=1
elif ! /usr/bin/python3 -c '
import json, sys
s = json.load(open(sys.argv[1]))["probes_reading_both_sides"]
assert list(s) == ["on_baffle"] and 0.0 < s["on_baffle"] < 1.0, s
t = s["on_baffle"]
print(f"ok   baffle probes: on_baffle reads both sides from t = {t:.3f} s; the probes off its faces do not")
' "$work/baffle-probes/summary.json"; then
  fail=1
fi
exit $fail
