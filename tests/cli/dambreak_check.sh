#!/usr/bin/env bash
# The dam break with an obstacle (scenarios/dambreak-obstacle-3d.toml) against the MARIN experiment
# at CI size: tools/dambreak_report.py --quick (l0 = 0.05 m, 5,280 particles, 0.8 s, about 15 s).
# A violent 3D impact on a box: the run must complete with nothing lost, no fluid particle may be
# outside the tank or inside the box in any frame, the particle count must hold, and the coarse
# run must follow the measured flow:
#   - the reservoir's level (H4) within HEIGHT_RMS_M rms of the gauge over the run: the gauges
#     locate the surface to a fraction of l0, and the reservoir's fall is the collapse itself
#     (a wrong gravity, fill or seed moves it by centimetres);
#   - the front reaching H3 (x = 1.488 m) and P1 (the box's face) within ARRIVAL_S of the
#     experiment: 0.06 s is 0.24 m at the front's 4 m/s, about five spacings of this coarse run;
#   - the pressure on the box's face after the impact (P1, mean over [0.6, 0.8] s, the flow
#     banked up against the box) within PRESSURE_FRACTION of the measured mean.
# The report's outputs (table, csv, json, three plots) must be written.
set -eu
slosh=$1
root=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
if ! /usr/bin/python3 -c 'import numpy, h5py, matplotlib' 2>/dev/null; then
  echo "FAIL: Debian's python3-numpy, python3-h5py and python3-matplotlib are needed (tools/install-deps.sh)"; exit 1
fi
/usr/bin/python3 "$root/tools/dambreak_report.py" --slosh "$slosh" --out "$work" --quick --threads 2 > "$work/log" 2>&1 \
  || { cat "$work/log"; echo "FAIL: the report stopped, or its run lost a particle or stopped early"; exit 1; }
for f in dambreak.md dambreak.csv dambreak.json pressure-time.png height-time.png error-walltime.png; do
  [ -s "$work/$f" ] || { echo "FAIL: $f missing"; exit 1; }
done
/usr/bin/python3 - "$work" "$root" <<'PY'
import json, os, sys
import h5py, numpy as np
work, root = sys.argv[1], sys.argv[2]
sys.path.insert(0, os.path.join(root, "tools"))
import dambreak_report as report

HEIGHT_RMS_M = 0.010       # m, a fifth of l0 = 0.05 m
ARRIVAL_S = 0.06           # s
PRESSURE_FRACTION = 0.35   # of the measured mean pressure on the face after the impact
TANK = (np.array([0.0, 0.0, 0.0]), np.array([3.22, 1.0, 1.6]))
BOX = (np.array([0.6635, 0.2955, 0.0]), np.array([0.8245, 0.6985, 0.161]))

run = os.path.join(work, "l0-0.05")
s = json.load(open(os.path.join(run, "summary.json")))
assert s["completed"] and s["particles_lost"] == 0 and s["nonfinite_particles"] == 0, s
failures = []
with h5py.File(os.path.join(run, "frames.h5"), "r") as h:
    frames = sorted(h["frames"].keys())
    for k in frames:
        g = h["frames"][k]
        x = g["position"][:]
        fluid = x[g["type"][:] == 0] if "type" in g else x
        if len(fluid) != s["particles"]:
            failures.append(f"frame {k}: {len(fluid)} fluid particles, the run has {s['particles']}")
        if not np.isfinite(x).all():
            failures.append(f"frame {k}: a non-finite position")
        outside = ((fluid < TANK[0]) | (fluid > TANK[1])).any(axis=1).sum()
        inside_box = ((fluid > BOX[0]) & (fluid < BOX[1])).all(axis=1).sum()
        if outside or inside_box:
            failures.append(f"frame {k} (t = {g.attrs['time']:.3f} s): {outside} particles outside the tank, {inside_box} inside the box")
assert len(frames) >= 10, frames

exp = report.read_experiment(report.DATA)
grid, sim, measured, m = report.compare(report.read_run(run), exp, 0.8)
h4 = m["H4"]["rms_mm"] / 1e3
if not h4 <= HEIGHT_RMS_M:
    failures.append(f"H4 rms {h4 * 1e3:.1f} mm against the gauge, above {HEIGHT_RMS_M * 1e3:g} mm")
for name, got, want in (("H3 wet", m["H3"]["wet_s"], m["H3"]["wet_exp_s"]), ("P1 arrival", m["P1"]["arrival_s"], m["P1"]["arrival_exp_s"])):
    if not abs(got - want) <= ARRIVAL_S:
        failures.append(f"{name} at {got:.3f} s, the experiment's at {want:.3f} s: more than {ARRIVAL_S} s apart")
late = (grid >= 0.6) & (grid <= 0.8)
p_sim, p_exp = sim["P1"][late].mean(), measured["P1"][late].mean()
if not abs(p_sim - p_exp) <= PRESSURE_FRACTION * p_exp:
    failures.append(f"P1 over [0.6, 0.8] s: {p_sim:.0f} Pa against the measured {p_exp:.0f} Pa, more than {PRESSURE_FRACTION:.0%} apart")
if failures:
    print("FAIL:\n  " + "\n  ".join(failures))
    sys.exit(1)
print(f"ok   dam break: {s['particles']} particles, {s['steps']} steps, {s['wall_time_s']:.1f} s; {len(frames)} frames in the tank, "
      f"none in the box; H4 rms {h4 * 1e3:.1f} mm; H3 wet {m['H3']['wet_s']:.3f} s (measured {m['H3']['wet_exp_s']:.3f}); "
      f"P1 arrival {m['P1']['arrival_s']:.3f} s (measured {m['P1']['arrival_exp_s']:.3f}); P1 over [0.6, 0.8] s {p_sim:.0f} Pa (measured {p_exp:.0f})")
PY
