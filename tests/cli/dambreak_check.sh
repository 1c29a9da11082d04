#!/usr/bin/env bash
# The dam break with an obstacle (scenarios/dambreak-obstacle-3d.toml) against the MARIN experiment
# at CI size: tools/dambreak_report.py --quick (l0 = 0.05 m, 5,280 particles, 0.8 s, about 15 s).
# A violent 3D impact on a box: the run must complete with nothing lost, no fluid particle may be
# outside the tank or inside the box in any frame (the walls as the run's scene.toml gives them),
# the particle count must hold, and the coarse run must follow the measured flow:
#   - HEIGHT_RMS_M: the reservoir's level (H4) within 10 mm rms of the gauge over the run, a fifth
#     of this run's l0: the gauges locate the surface to a fraction of l0, and the reservoir's fall
#     is the collapse itself (a wrong gravity, fill or seed moves it by centimetres);
#   - ARRIVAL_S: the front reaching H3 (x = 1.488 m) and P1 (the box's face) within 0.06 s of the
#     experiment, about 15 % of the front's 0.39 s travel to the box: a wrong gravity, density or
#     collapse moves it by more. The model's front is late at every l0 studied (docs/validation.md:
#     P1 28-50 ms, H3 24-40 ms in session 23's study); this coarse run's is the latest (H3 40 ms,
#     P1 50 ms), so the check leaves 20 ms for noise at H3 and 10 ms at P1: a front that got later
#     still would fail it;
#   - IMPULSE_FRACTION: P1's impulse over the impact (0.35-0.65 s) within 30 % of the measured.
#     The study's three resolutions give -17 to +8 % (this run -16 %); the impulse, unlike the peak,
#     is not set by the first contact's one-step spike.
# The report's outputs (table, csv, json, four plots) must be written. The wall guard's pushes
# (particles moved back to 0.1 l0 from a wall) are printed: keeping the box empty is its job.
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
for f in dambreak.md dambreak.csv dambreak.json pressure-time.png pressure-top.png height-time.png error-walltime.png; do
  [ -s "$work/$f" ] || { echo "FAIL: $f missing"; exit 1; }
done
/usr/bin/python3 - "$work" "$root" <<'PY'
import json, os, sys, tomllib
import h5py, numpy as np
work, root = sys.argv[1], sys.argv[2]
sys.path.insert(0, os.path.join(root, "tools"))
import dambreak_report as report

HEIGHT_RMS_M = 0.010       # m
ARRIVAL_S = 0.06           # s
IMPULSE_FRACTION = 0.30

run = os.path.join(work, "l0-0.05")
s = json.load(open(os.path.join(run, "summary.json")))
walls = {w["name"]: w for w in tomllib.load(open(os.path.join(run, "scene.toml"), "rb"))["walls"]}
TANK = (np.array(walls["tank"]["min"]), np.array(walls["tank"]["max"]))
BOX = (np.array(walls["obstacle"]["min"]), np.array(walls["obstacle"]["max"]))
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
imp, imp_exp = m["P1"]["impulse_pa_s"], m["P1"]["impulse_exp_pa_s"]
if not abs(imp - imp_exp) <= IMPULSE_FRACTION * imp_exp:
    failures.append(f"P1's impulse over the impact {imp:.0f} Pa s against the measured {imp_exp:.0f}, more than {IMPULSE_FRACTION:.0%} apart")
if failures:
    print("FAIL:\n  " + "\n  ".join(failures))
    sys.exit(1)
print(f"ok   dam break: {s['particles']} particles, {s['steps']} steps, {s['wall_time_s']:.1f} s; {len(frames)} frames in the tank, "
      f"none in the box (guard pushes {s['guard']['pushed_out']}); H4 rms {h4 * 1e3:.1f} mm; H3 wet {m['H3']['wet_s']:.3f} s "
      f"(measured {m['H3']['wet_exp_s']:.3f}); P1 arrival {m['P1']['arrival_s']:.3f} s (measured {m['P1']['arrival_exp_s']:.3f}); "
      f"P1 impulse {imp:.0f} Pa s (measured {imp_exp:.0f})")
PY
