#!/usr/bin/env bash
# The corner study at CI size (30-degree 2D tank, l0 = 0.04 m, 1.2 s, both wall models): it must
# finish with nothing lost, and its probe values (which its errors are computed from) must agree
# with an independent computation from the HDF5 frames: a kernel-weighted linear least-squares fit
# of the particle pressures at the probe point, written here in numpy.
set -eu
slosh=$1
root=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
if ! /usr/bin/python3 -c 'import numpy, h5py, matplotlib' 2>/dev/null; then
  echo "FAIL: Debian's python3-numpy, python3-h5py and python3-matplotlib are needed (tools/install-deps.sh)"; exit 1
fi
/usr/bin/python3 "$root/tools/corner_study.py" --slosh "$slosh" --out "$work" --angles 30 --l0 0.04 --end 1.2 > "$work/log" \
  || { cat "$work/log"; echo "FAIL: study reported a lost particle or an incomplete run"; exit 1; }
/usr/bin/python3 - "$work" <<'PY'
import csv, os, sys
import h5py, numpy as np
out = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(out, "corner-study.csv"))))
assert len(rows) == 2, rows
for r in rows:
    run = os.path.join(out, f"{r['model']}-30-2d-l0-0.04")
    probe = {round(float(a["time"]), 9): float(a["bottom_centre"]) for a in csv.DictReader(open(os.path.join(run, "probes.csv")))}
    re = 2.1 * 0.04
    point = np.array([0.8, 0.0])
    checked = 0
    with h5py.File(os.path.join(run, "frames.h5"), "r") as h:
        for k in sorted(h["frames"].keys()):
            g = h["frames"][k]
            t = round(float(g.attrs["time"]), 9)
            if t not in probe:
                continue
            d = (g["position"][:, :2] - point) / re
            w = np.clip(1 - (d ** 2).sum(1), 0, None) ** 3
            A = np.c_[np.ones(len(d)), d]
            M = (A * w[:, None]).T @ A
            b = (A * w[:, None]).T @ g["pressure"][:]
            ev = np.linalg.eigvalsh(M)
            average = b[0] / M[0, 0]
            value = average
            if ev[0] > 1e-6 * ev[-1]:  # the fit, held within twice the spread of what it fits
                seen = g["pressure"][:][w > 0]
                reach = 2.0 * (seen.max() - seen.min())
                value = average + np.clip(np.linalg.solve(M, b)[0] - average, -reach, reach)
            assert abs(value - probe[t]) <= 1e-6 * max(abs(value), 1.0), (r["model"], t, value, probe[t])
            checked += 1
    assert checked >= 10, checked
    assert r["particles_lost"] == "0" and r["completed"] == "True", r
    print(f"ok   {r['model']}: {checked} frames agree with probes.csv; error_5s {r['error_5s_pct']} %")
PY
for f in corner-study.csv corner-study.md pressure-time.png pressure-depth.png error-l0.png error-walltime.png; do
  [ -s "$work/$f" ] || { echo "FAIL: $f missing"; exit 1; }
done
echo "ok   corner study outputs"
