#!/usr/bin/env bash
# tools/speed_report.py --quick (issue #7): both cases at two coarse resolutions. Every file it
# promises must be written, every figure in speed.csv must be finite and positive where it is a
# cost, the phase split of every run must sum to one, and speed.md must state the two fitted
# exponents as numbers.
set -eu
slosh=$1
root=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
if ! /usr/bin/python3 -c 'import numpy, matplotlib' 2>/dev/null; then
  echo "FAIL: Debian's python3-numpy and python3-matplotlib are needed (tools/install-deps.sh)"; exit 1
fi
/usr/bin/python3 "$root/tools/speed_report.py" --quick --slosh "$slosh" --out "$work" > "$work/log" \
  || { cat "$work/log"; echo "FAIL: speed report reported a lost particle or an incomplete run"; exit 1; }
for f in speed.csv speed.json speed.md speed-fits.json hydrostatic-pareto.png sloshing-free-pareto.png; do
  [ -s "$work/$f" ] || { echo "FAIL: $f missing or empty"; exit 1; }
done
/usr/bin/python3 - "$work" <<'PY'
import csv, json, math, os, sys
out = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(out, "speed.csv"))))
cases = {r["case"] for r in rows}
assert cases == {"hydrostatic", "sloshing-free"}, cases
assert len(rows) == 4, len(rows)
for r in rows:
    for k in ("wall_time_s", "us_per_particle_step", "ppe_iterations_mean", "particles", "steps"):
        v = float(r[k])
        assert math.isfinite(v) and v > 0, (r["case"], r["l0_m"], k, v)
    e = float(r["error"])
    assert math.isfinite(e) and e >= 0, (r["case"], r["l0_m"], "error", e)
    split = sum(float(v) for k, v in r.items() if k.startswith("split_"))
    assert abs(split - 1) < 1e-9, (r["case"], r["l0_m"], "phase split sums to", split)
    assert r["completed"] == "True" and r["particles_lost"] == "0", r
fits = json.load(open(os.path.join(out, "speed-fits.json")))
for key, f in fits.items():
    for k, v in f.items():
        assert v is not None and math.isfinite(v), (key, k, v)
md = open(os.path.join(out, "speed.md")).read()
assert md.count("observed convergence order") == 2 and "n/a" not in md.split("Phase split")[0], md
print("ok   speed report: " + ", ".join(f"{k} order {f['convergence_order']:.2f}, cost exponent {f['cost_exponent']:.2f}" for k, f in fits.items()))
PY
