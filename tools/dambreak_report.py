#!/usr/bin/python3
"""Dam break with an obstacle against the MARIN experiment (Kleefsman et al. 2005, SPHERIC test 2).

Runs scenarios/dambreak-obstacle-3d.toml at each l0 and compares its probes with the measured
data (assets/kleefsman-2005-dambreak/measurements.dat, a copy of ../shared/data/kleefsman-2005-dambreak;
--data FILE for another), each run's wall time beside its errors:
  - P1 and P3, the pressures on the box's face towards the water that the G-StoP paper compares
    (its "P1" and "P2", 0.021 and 0.101 m above the floor), and P2, P4 beside them: the time the
    pressure first exceeds 1 kPa (the front's arrival), the peak, and the mean difference from
    the experiment over the impact and after it, as a fraction of the measured peak;
  - H2 (x = 0.992 m, between the box and the gate) and H4 (x = 2.638 m, the reservoir) water
    heights: the rms difference over the run, in mm; H3 (x = 1.488 m): the time it first reads
    2 cm of water, the front's passage.
Writes DIR/dambreak.md (the table, the observed orders), DIR/dambreak.csv, DIR/dambreak.json and
plots: pressure-time.png (P1-P4 against the experiment), height-time.png (H1-H4), error-walltime.png
(error against wall time, log-log).

How the two are compared (docs/decisions.md, "Dam break with an obstacle"):
  - Both are resampled to 1 kHz (the experiment's rate; the run writes a row every 2 ms) and
    averaged over FILTER_S = 10 ms, centred. At l0 = 0.025 m a particle crosses a spacing in about
    6 ms at the front's 4 m/s, so the model resolves nothing shorter; unfiltered, its first contact
    with the box is a pressure spike one or two steps long (an incompressible model's impact),
    and a peak would compare that spike.
  - The experiment's pressures carry offsets of a few tens of Pa before the water arrives: the
    mean over [0, 0.3] s is taken off each (the front reaches the box at about 0.39 s).
  - A probe with no fluid within its reach reads NaN: a dry sensor, 0 Pa or 0 m of water.
  - The data file's columns "H1" and "H3" are swapped against the gauges' positions (its README):
    the gauge at x = 0.496 m is the column "H3", the one at 1.488 m the column "H1".

Usage: tools/dambreak_report.py [--out DIR] [--l0 0.05,0.035,0.025] [--end 2.0] [--threads N]
                                [--slosh PATH] [--data FILE] [--quick]
The default study (three resolutions, 2 s) takes about 15 minutes on 2 cores; --quick runs l0 =
0.05 m to 0.8 s (about 15 s). Runs under Debian's /usr/bin/python3 (numpy, matplotlib).
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENE = os.path.join(ROOT, "scenarios", "dambreak-obstacle-3d.toml")
DATA = os.path.join(ROOT, "assets", "kleefsman-2005-dambreak", "measurements.dat")

FILTER_S = 0.010         # s, centred moving average applied to both records (see above)
RATE_HZ = 1000.0         # the common sampling rate, the experiment's
OFFSET_WINDOW = (0.0, 0.3)   # s, dry before the front arrives: the pressure offsets' window
ARRIVAL_PA = 1000.0      # Pa, a sensor "hit" by the front (the data README's own figure)
WET_M = 0.02             # m, a gauge "wet" (the front has passed it)
PRESSURE_WINDOW_START = 0.3  # s, pressure differences are averaged from here to the end
# s, the impact: its pressure impulse (the integral of p over this window) does not depend on the
# filter, and a spike of one step adds little to it (50 kPa for 2 ms is 100 Pa s, against about
# 1,500 Pa s measured at P1).
IMPACT_WINDOW = (0.35, 0.65)
COLUMN_M3 = 1.228 * 1.0 * 0.55  # m^3, the water column at rest
PRESSURES = ["P1", "P2", "P3", "P4"]
HEIGHTS = ["H1", "H2", "H3", "H4"]
# The data file's column for each gauge named by its position (the swap in its README).
DATA_COLUMN = {"P1": "P1 (Pa)", "P2": "P2 (Pa)", "P3": "P3 (Pa)", "P4": "P4 (Pa)",
               "H1": "H3 (m)", "H2": "H2 (m)", "H3": "H1 (m)", "H4": "H4 (m)"}


def read_experiment(path):
    with open(path) as f:
        head = f.readline()
    # The header is "Time (s) P1 (Pa) ...": names of two words each.
    words = head.split()
    names = [" ".join(words[i:i + 2]) for i in range(0, len(words), 2)]
    d = np.loadtxt(path, skiprows=1)
    if d.shape[1] != len(names) or names[0] != "Time (s)":
        sys.exit(f"{path}: expected the header 'Time (s) P1 (Pa) ... H4 (m)' and {len(names)} columns; "
                 f"got {d.shape[1]} columns")
    cols = {n: d[:, i] for i, n in enumerate(names)}
    out = {"time": cols["Time (s)"]}
    for probe, col in DATA_COLUMN.items():
        if col not in cols:
            sys.exit(f"{path}: no column '{col}' (for the gauge {probe})")
        out[probe] = cols[col].copy()
    dry = (out["time"] >= OFFSET_WINDOW[0]) & (out["time"] <= OFFSET_WINDOW[1])
    for p in PRESSURES:
        out[p] -= out[p][dry].mean()
    return out


def read_run(run_dir):
    with open(os.path.join(run_dir, "probes.csv")) as f:
        rows = list(csv.DictReader(f))
    out = {"time": np.array([float(r["time"]) for r in rows])}
    for p in PRESSURES + HEIGHTS:
        v = np.array([float(r[p]) for r in rows])
        out[p] = np.where(np.isnan(v), 0.0, v)  # no fluid within reach: a dry sensor
    return out


def resampled(t, v, grid):
    """v on the common grid, averaged over FILTER_S (centred)."""
    on_grid = np.interp(grid, t, v)
    n = max(1, int(round(FILTER_S * RATE_HZ)))
    kernel = np.ones(n) / n
    padded = np.pad(on_grid, (n // 2, n - 1 - n // 2), mode="edge")
    return np.convolve(padded, kernel, mode="valid")


def first_time(grid, v, level):
    i = np.flatnonzero(v > level)
    return float(grid[i[0]]) if len(i) else math.nan


def impulse(grid, v):
    w = (grid >= IMPACT_WINDOW[0]) & (grid <= IMPACT_WINDOW[1])
    return float(np.sum(v[w]) / RATE_HZ) if w.any() else math.nan


def compare(sim, exp, end):
    grid = np.arange(0.0, end + 0.5 / RATE_HZ, 1.0 / RATE_HZ)
    grid = grid[grid <= min(end, sim["time"][-1], exp["time"][-1])]
    s = {k: resampled(sim["time"], sim[k], grid) for k in PRESSURES + HEIGHTS}
    e = {k: resampled(exp["time"], exp[k], grid) for k in PRESSURES + HEIGHTS}
    m = {}
    after = grid >= PRESSURE_WINDOW_START
    for p in PRESSURES:
        peak = float(e[p].max())
        m[p] = {"arrival_s": first_time(grid, s[p], ARRIVAL_PA), "arrival_exp_s": first_time(grid, e[p], ARRIVAL_PA),
                "peak_pa": float(s[p].max()), "peak_exp_pa": peak,
                "mean_diff_of_peak": float(np.mean(np.abs(s[p][after] - e[p][after])) / peak),
                "impulse_pa_s": impulse(grid, s[p]), "impulse_exp_pa_s": impulse(grid, e[p])}
    for h in HEIGHTS:
        m[h] = {"rms_mm": float(np.sqrt(np.mean((s[h] - e[h]) ** 2)) * 1e3),
                "wet_s": first_time(grid, s[h], WET_M), "wet_exp_s": first_time(grid, e[h], WET_M)}
    return grid, s, e, m


def run(args, l0, out):
    path = os.path.join(out, "summary.json")
    if args.reuse and os.path.exists(path):
        with open(path) as f:
            s = json.load(f)
        if s.get("completed") and s.get("l0") == l0 and s.get("end_time_s") == args.end:
            print(f"reusing {out} (--reuse)", flush=True)
            s["exit_status"] = 0
            return s
    cmd = [args.slosh, "run", SCENE, "--out", out, "-q", "--set", f"simulation.l0={l0}",
           "--set", f"simulation.end_time={args.end}"]
    if args.threads:
        cmd += ["--threads", str(args.threads)]
    print("running:", " ".join(cmd), flush=True)
    rc = subprocess.call(cmd)
    path = os.path.join(out, "summary.json")
    if not os.path.exists(path):
        sys.exit(f"{out}: the run wrote no summary.json (exit {rc})")
    with open(path) as f:
        s = json.load(f)
    s["exit_status"] = rc
    return s


def order(l0s, errors):
    """Observed order: the slope of log(error) against log(l0), least squares (NaN under 2 points)."""
    pts = [(math.log(a), math.log(b)) for a, b in zip(l0s, errors) if b > 0 and math.isfinite(b)]
    if len(pts) < 2:
        return math.nan
    x, y = np.array(pts).T
    return float(np.polyfit(x, y, 1)[0])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(ROOT, "runs", "dambreak-report"))
    ap.add_argument("--l0", default="0.05,0.034375,0.025",
                    help="comma-separated particle spacings, m (the defaults seed the 0.55 m column in 11, 16 and 22 whole rows)")
    ap.add_argument("--end", type=float, default=2.0, help="s, the runs' end time")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--slosh", default=os.path.join(ROOT, "build", "release", "slosh"))
    ap.add_argument("--data", default=DATA, help="the measured data (measurements.dat)")
    ap.add_argument("--quick", action="store_true", help="l0 = 0.05 m to 0.8 s: a smoke test of the tool")
    ap.add_argument("--reuse", action="store_true", help="keep a completed run already in DIR with the same l0 and end time")
    args = ap.parse_args()
    if args.quick:
        args.l0, args.end = "0.05", 0.8
    try:
        l0s = [float(v) for v in args.l0.split(",")]
    except ValueError:
        sys.exit(f"--l0 {args.l0}: expected comma-separated spacings in m, such as 0.05,0.035")
    if not l0s or any(not (0 < v < 0.2) for v in l0s):
        sys.exit(f"--l0 {args.l0}: each spacing must lie in (0, 0.2) m (the water column is 0.55 m deep)")
    if not (args.end > PRESSURE_WINDOW_START):
        sys.exit(f"--end {args.end}: must be after {PRESSURE_WINDOW_START} s (the front reaches the box at about 0.39 s)")
    if not os.path.exists(args.data):
        sys.exit(f"{args.data}: the measured data is missing (pass --data FILE)")
    if not os.path.exists(args.slosh):
        sys.exit(f"{args.slosh}: no slosh binary (build it: cmake --preset release && cmake --build --preset release)")
    os.environ.setdefault("OMP_WAIT_POLICY", "passive")
    os.makedirs(args.out, exist_ok=True)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    exp = read_experiment(args.data)
    results = []
    for l0 in sorted(l0s, reverse=True):
        out = os.path.join(args.out, f"l0-{l0:g}")
        t0 = time.time()
        s = run(args, l0, out)
        sim = read_run(out)
        grid, fs, fe, m = compare(sim, exp, args.end)
        results.append({"l0": l0, "summary": s, "grid": grid, "sim": fs, "exp": fe, "metrics": m,
                        "elapsed_s": time.time() - t0})

    rows = []
    for r in results:
        s, m = r["summary"], r["metrics"]
        row = {"l0": r["l0"], "particles": s["particles"], "steps": s["steps"], "wall_time_s": round(s["wall_time_s"], 1),
               "us_per_particle_step": round(s["wall_time_s"] * 1e6 / max(1, s["particles"] * s["steps"]), 2),
               "lost": s["particles_lost"], "completed": s["completed"],
               "water_volume_ratio": round(s["particles"] * r["l0"] ** 3 / COLUMN_M3, 4)}
        for p in PRESSURES:
            row[f"{p}_arrival_s"] = round(m[p]["arrival_s"], 3)
            row[f"{p}_peak_kpa"] = round(m[p]["peak_pa"] / 1e3, 2)
            row[f"{p}_mean_diff_pct"] = round(100 * m[p]["mean_diff_of_peak"], 1)
            row[f"{p}_impulse_pa_s"] = round(m[p]["impulse_pa_s"], 0)
        for h in HEIGHTS:
            row[f"{h}_rms_mm"] = round(m[h]["rms_mm"], 1)
        row["H3_wet_s"] = round(m["H3"]["wet_s"], 3)
        rows.append(row)
    with open(os.path.join(args.out, "dambreak.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)

    e0 = results[0]["metrics"]
    md = ["# Dam break with an obstacle against experiment (Kleefsman et al. 2005)", "",
          f"Scene: scenarios/dambreak-obstacle-3d.toml, {args.end:g} s. Measured data: {os.path.relpath(args.data, ROOT)}.",
          f"Both records at 1 kHz, averaged over {FILTER_S * 1e3:g} ms; the experiment's pressure offsets "
          f"(mean over [0, 0.3] s) removed. Pressure differences averaged over [{PRESSURE_WINDOW_START:g}, {args.end:g}] s, "
          "as a percentage of the measured (filtered) peak.", "",
          "## The experiment (filtered)", "",
          f"| sensor | arrival (> 1 kPa) | peak | impulse over [{IMPACT_WINDOW[0]:g}, {IMPACT_WINDOW[1]:g}] s |", "|---|---|---|---|"]
    for p in PRESSURES:
        md.append(f"| {p} | {e0[p]['arrival_exp_s']:.3f} s | {e0[p]['peak_exp_pa'] / 1e3:.2f} kPa | {e0[p]['impulse_exp_pa_s']:.0f} Pa s |")
    md += ["", f"H3 (x = 1.488 m) first reads 2 cm at {e0['H3']['wet_exp_s']:.3f} s.", "",
           "## Runs", "",
           "Water: the seeded volume (particles x l0^3) over the column's 0.675 m^3. Diff: the mean difference over "
           f"[{PRESSURE_WINDOW_START:g}, {args.end:g}] s over the measured peak. Impulse over [{IMPACT_WINDOW[0]:g}, {IMPACT_WINDOW[1]:g}] s.", "",
           "| l0 (m) | particles | water | steps | wall time (s) | us/particle-step | lost | P1 arrival (s) | P1 peak (kPa) | P1 impulse (Pa s) | P1 diff | P3 peak (kPa) | P3 impulse (Pa s) | P3 diff | H2 rms (mm) | H4 rms (mm) | H3 wet (s) |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        md.append(f"| {r['l0']:g} | {r['particles']} | {r['water_volume_ratio']:.3f} | {r['steps']} | {r['wall_time_s']} | {r['us_per_particle_step']} | {r['lost']} | "
                  f"{r['P1_arrival_s']} | {r['P1_peak_kpa']} | {r['P1_impulse_pa_s']:.0f} | {r['P1_mean_diff_pct']} % | "
                  f"{r['P3_peak_kpa']} | {r['P3_impulse_pa_s']:.0f} | {r['P3_mean_diff_pct']} % | "
                  f"{r['H2_rms_mm']} | {r['H4_rms_mm']} | {r['H3_wet_s']} |")
    l0_list = [r["l0"] for r in results]
    orders = {"P1_mean_diff": order(l0_list, [r["metrics"]["P1"]["mean_diff_of_peak"] for r in results]),
              "P3_mean_diff": order(l0_list, [r["metrics"]["P3"]["mean_diff_of_peak"] for r in results]),
              "H2_rms": order(l0_list, [r["metrics"]["H2"]["rms_mm"] for r in results]),
              "H4_rms": order(l0_list, [r["metrics"]["H4"]["rms_mm"] for r in results])}
    md += ["", "Observed order (slope of log error against log l0; NaN with one resolution): " +
           ", ".join(f"{k} {v:.2f}" for k, v in orders.items()) + ".", ""]
    if len(results) >= 2:
        n = [r["summary"]["particles"] for r in results]
        w = [r["summary"]["wall_time_s"] for r in results]
        growth = order(n, w)
        md.append(f"Wall time grows as particles^{growth:.2f} from {n[0]} to {n[-1]} particles (the step shrinks with l0 as well).")
        orders["wall_time_vs_particles"] = growth
    with open(os.path.join(args.out, "dambreak.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    with open(os.path.join(args.out, "dambreak.json"), "w") as f:
        json.dump({"end_s": args.end, "filter_s": FILTER_S, "runs": rows, "orders": orders,
                   "experiment": {k: v for k, v in e0.items()}}, f, indent=1, default=float)

    # Plots.
    colours = plt.cm.viridis(np.linspace(0.0, 0.8, len(results)))
    for name, keys, unit, scale in (("pressure-time.png", PRESSURES, "kPa", 1e-3), ("height-time.png", HEIGHTS, "m", 1.0)):
        fig, axes = plt.subplots(len(keys), 1, figsize=(8, 2.4 * len(keys)), sharex=True)
        for ax, k in zip(axes, keys):
            ax.plot(results[0]["grid"], results[0]["exp"][k] * scale, color="black", lw=1.2, label="experiment")
            for r, c in zip(results, colours):
                ax.plot(r["grid"], r["sim"][k] * scale, color=c, lw=1.0, label=f"slosh l0 = {r['l0']:g} m")
            ax.set_ylabel(f"{k} ({unit})")
            ax.grid(alpha=0.3)
        axes[0].legend(fontsize=8, loc="upper right")
        axes[-1].set_xlabel("t (s)")
        fig.suptitle(f"Dam break with an obstacle: {'pressures on the box' if keys is PRESSURES else 'water heights'} "
                     f"({FILTER_S * 1e3:g} ms average)")
        fig.tight_layout()
        fig.savefig(os.path.join(args.out, name), dpi=110)
        plt.close(fig)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    wt = [r["summary"]["wall_time_s"] for r in results]
    for label, vals in (("P1 mean diff / peak", [r["metrics"]["P1"]["mean_diff_of_peak"] for r in results]),
                        ("P3 mean diff / peak", [r["metrics"]["P3"]["mean_diff_of_peak"] for r in results]),
                        ("H2 rms / 0.55 m", [r["metrics"]["H2"]["rms_mm"] / 550 for r in results]),
                        ("H4 rms / 0.55 m", [r["metrics"]["H4"]["rms_mm"] / 550 for r in results])):
        ax.loglog(wt, vals, "o-", label=label)
    for r, x in zip(results, wt):
        ax.annotate(f"l0 {r['l0']:g}", (x, r["metrics"]["P1"]["mean_diff_of_peak"]), fontsize=7)
    ax.set_xlabel("wall time (s)")
    ax.set_ylabel("error (fraction)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    ax.set_title("Dam break: error against wall time")
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "error-walltime.png"), dpi=110)
    plt.close(fig)
    print("\n".join(md))
    print(f"wrote {args.out}/dambreak.md, dambreak.csv, dambreak.json, pressure-time.png, height-time.png, error-walltime.png")
    bad = [r for r in rows if r["lost"] != 0 or not r["completed"]]
    if bad:
        print(f"FAIL: {len(bad)} run(s) lost particles or stopped early", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
