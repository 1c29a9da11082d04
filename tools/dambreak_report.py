#!/usr/bin/python3
"""Dam break with an obstacle against the MARIN experiment (Kleefsman et al. 2005, SPHERIC test 2).

Runs scenarios/dambreak-obstacle-3d.toml at each l0 and compares its probes with the measured
data (assets/kleefsman-2005-dambreak/measurements.dat, a copy of ../shared/data/kleefsman-2005-dambreak;
--data FILE for another), each run's wall time beside its errors:
  - the pressures P1-P4 on the box's face towards the water (P1 and P3 are the ones the G-StoP
    paper plots, as its "P1" and "P2", 0.021 and 0.101 m above the floor) and P5-P8 on its top:
    the time each first exceeds 1 kPa (the front's arrival), the peak, the impulse over the impact
    (IMPACT_WINDOW) and the mean pressure after it, each against the measured one;
  - the water heights H1-H4: the rms difference over the run, in mm, and the time each first reads
    2 cm of water (the front's passage).
These are differences from one experiment at a few coarse resolutions, not a convergence study:
the experiment is not the model's limit, and the report gives no order.
Writes DIR/dambreak.md (the tables), DIR/dambreak.csv, DIR/dambreak.json and plots:
pressure-time.png (P1-P4 against the experiment, raw and averaged), pressure-top.png (P5-P8),
height-time.png (H1-H4) and error-walltime.png (error against wall time, log-log).

How the two are compared (docs/decisions.md, "Dam break with an obstacle"):
  - Both are resampled to 1 kHz (the experiment's rate; the run writes a row at the first step
    past each 2 ms) and averaged over FILTER_S = 11 ms, centred. At l0 = 0.025 m a particle
    crosses a spacing in about 6 ms at the front's 4 m/s, so the model resolves nothing shorter;
    unfiltered, its first contact with the box is a pressure spike one or two steps long (an
    incompressible model's impact), and a peak compares that spike. At l0 = 0.05 m (12 ms a
    spacing) spikes survive the average: judge the impact by its impulse.
  - A probe reads the fluid within re = 2.1 l0 of its point (the scene's radius 0): at l0 = 0.05 m
    that is 0.105 m, most of the 0.161 m face, so P1-P3 are then nearly one reading.
  - The experiment's pressures carry offsets of a few tens of Pa before the water arrives: the
    mean over [0, 0.3] s is taken off each (the front reaches the box at about 0.39 s). The
    heights are taken as measured (H4 reads 0.547 m at t = 0 for a 0.55 m column).
  - A probe with no fluid within its reach, or all of it behind a wall (a probe reads only the
    fluid it can see, engine/probes.hpp), reads NaN: a dry sensor, 0 Pa or 0 m of water. The
    fraction of such rows is in the csv and json; a sensor NaN in every row is named.
  - A run that stops early (exit 3) is reported with the time it reached, and no figure for a
    window it did not reach.
  - The data file's columns "H1" and "H3" are swapped against the gauges' positions (its README):
    the gauge at x = 0.496 m is the column "H3", the one at 1.488 m the column "H1".

Usage: tools/dambreak_report.py [--out DIR] [--l0 0.05,0.034375,0.025] [--end 2.0] [--threads N]
                                [--set KEY=VALUE ...] [--slosh PATH] [--data FILE] [--quick] [--reuse]
The default study (three resolutions, 2 s) takes about 13 minutes on 2 cores; --quick runs l0 =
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

FILTER_S = 0.011         # s, centred moving average applied to both records (see above; 11 samples: centred exactly)
RATE_HZ = 1000.0         # the common sampling rate, the experiment's
OFFSET_WINDOW = (0.0, 0.3)   # s, dry before the front arrives: the pressure offsets' window
ARRIVAL_PA = 1000.0      # Pa, a sensor "hit" by the front (the data README's own figure)
WET_M = 0.02             # m, a gauge "wet" (the front has passed it)
# s, the impact: its pressure impulse (the integral of p over this window) does not depend on the
# filter, and a spike of one step adds little to it (50 kPa for 2 ms is 100 Pa s, against about
# 1,500 Pa s measured at P1).
IMPACT_WINDOW = (0.35, 0.65)
AFTER_START = 0.65       # s, from here to the end: the flow banked up against the box
COLUMN_M3 = 1.228 * 1.0 * 0.55  # m^3, the water column at rest
FACE = ["P1", "P2", "P3", "P4"]   # the face towards the water, from the floor up
TOP = ["P5", "P6", "P7", "P8"]    # the top, from the front edge back
PRESSURES = FACE + TOP
PAPER_NAME = {"P1": "the paper's P1", "P3": "the paper's P2"}
HEIGHTS = ["H1", "H2", "H3", "H4"]
# The data file's column for each gauge named by its position (the swap in its README).
DATA_COLUMN = dict({p: f"{p} (Pa)" for p in PRESSURES}, H1="H3 (m)", H2="H2 (m)", H3="H1 (m)", H4="H4 (m)")


def read_experiment(path):
    with open(path) as f:
        head = f.readline()
    # The header is "Time (s) P1 (Pa) ...": names of two words each.
    words = head.split()
    names = [" ".join(words[i:i + 2]) for i in range(0, len(words), 2)]
    if names[:1] != ["Time (s)"]:
        sys.exit(f"{path}:1: expected the header 'Time (s) P1 (Pa) ... P8 (Pa) H1 (m) ... H4 (m)'; got '{head.strip()[:80]}'")
    try:
        d = np.loadtxt(path, skiprows=1, ndmin=2)
    except ValueError as e:
        sys.exit(f"{path}: a row that is not {len(names)} numbers ({e})")
    if d.shape[0] < 2 or d.shape[1] != len(names):
        sys.exit(f"{path}: expected rows of {len(names)} numbers, as its header names; got {d.shape[0]} rows of {d.shape[1]}")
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
    path = os.path.join(run_dir, "probes.csv")
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if len(rows) < 2:
        sys.exit(f"{path}: fewer than two rows; the run wrote almost nothing")
    out = {"time": np.array([float(r["time"]) for r in rows]), "nan_fraction": {}}
    for p in PRESSURES + HEIGHTS:
        if p not in rows[0]:
            sys.exit(f"{path}: no column '{p}': is this a run of scenarios/dambreak-obstacle-3d.toml?")
        v = np.array([float(r[p]) for r in rows])
        # NaN: no fluid within the probe's reach, or all of it behind a wall (engine/probes.hpp): a
        # dry sensor, 0 Pa or 0 m of water. The fraction of such rows is reported beside.
        out["nan_fraction"][p] = float(np.mean(np.isnan(v)))
        out[p] = np.where(np.isnan(v), 0.0, v)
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
    # [start, end): 300 samples of 1 ms for the 0.3 s window
    w = (grid >= IMPACT_WINDOW[0] - 0.5 / RATE_HZ) & (grid < IMPACT_WINDOW[1] - 0.5 / RATE_HZ)
    return float(np.sum(v[w]) / RATE_HZ) if w.any() else math.nan


def compare(sim, exp, end):
    """Both records on the common grid (averaged), and the figures of each probe. The measured
    figures are over the whole of [0, end]; a run that stopped early gets NaN for every figure
    whose window it did not reach (an impulse over half the impact is no impulse)."""
    grid = np.arange(0.0, end + 0.5 / RATE_HZ, 1.0 / RATE_HZ)
    grid = grid[grid <= min(end, exp["time"][-1])]
    ran_to = float(sim["time"][-1])
    reached = lambda t: ran_to + 0.5 / RATE_HZ >= t
    # Past the run's last row the run's record is held at its last value (np.interp), and left out
    # of every figure below.
    s = {k: resampled(sim["time"], sim[k], grid) for k in PRESSURES + HEIGHTS}
    e = {k: resampled(exp["time"], exp[k], grid) for k in PRESSURES + HEIGHTS}
    ran = grid <= ran_to
    m = {"ran_to_s": ran_to}
    after = grid >= AFTER_START

    for p in PRESSURES:
        m[p] = {"arrival_s": first_time(grid[ran], s[p][ran], ARRIVAL_PA), "arrival_exp_s": first_time(grid, e[p], ARRIVAL_PA),
                "peak_pa": float(s[p].max()) if reached(end) else math.nan, "peak_exp_pa": float(e[p].max()),
                "impulse_pa_s": impulse(grid, s[p]) if reached(IMPACT_WINDOW[1]) else math.nan,
                "impulse_exp_pa_s": impulse(grid, e[p]),
                "after_mean_pa": float(s[p][after].mean()) if after.any() and reached(end) else math.nan,
                "after_mean_exp_pa": float(e[p][after].mean()) if after.any() else math.nan,
                "nan_fraction": sim["nan_fraction"][p]}
    for h in HEIGHTS:
        m[h] = {"rms_mm": float(np.sqrt(np.mean((s[h] - e[h]) ** 2)) * 1e3) if reached(end) else math.nan,
                "wet_s": first_time(grid[ran], s[h][ran], WET_M), "wet_exp_s": first_time(grid, e[h], WET_M),
                "nan_fraction": sim["nan_fraction"][h]}
    return grid, s, e, m


def pct(a, b):
    """a against b, as a signed percentage."""
    return 100.0 * (a - b) / b if b and math.isfinite(a) and math.isfinite(b) else math.nan


# Pa s: a measured impulse below this (the top's sensors stay dry during the impact: the water
# leaves the box's front edge) is no base for a percentage; the table then gives the value alone.
IMPULSE_FLOOR_PA_S = 100.0
AFTER_FLOOR_PA = 100.0   # Pa, the same for the mean pressure after the impact


def against(value, measured, floor=0.0):
    if not math.isfinite(value):
        return NOT_REACHED
    return f"{value:.0f} ({pct(value, measured):+.0f} %)" if abs(measured) > floor else f"{value:.0f}"


NOT_REACHED = "-"  # a figure whose window the run did not reach (it stopped early)


def fmt(value, spec):
    return format(value, spec) if math.isfinite(value) else NOT_REACHED


def finite_or_none(x):
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: finite_or_none(v) for k, v in x.items()}
    if isinstance(x, list):
        return [finite_or_none(v) for v in x]
    return x


def slosh_version(slosh):
    try:
        return subprocess.run([slosh, "--version"], capture_output=True, text=True, timeout=30).stdout.strip()
    except (OSError, subprocess.TimeoutExpired):
        return ""


def sha256(path):
    import hashlib
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def run(args, l0, out):
    """Runs the scene at l0 into out (or, with --reuse, keeps a completed run there made by the same
    binary with the same overrides) and returns its summary."""
    path = os.path.join(out, "summary.json")
    sets = [f"simulation.l0={l0}", f"simulation.end_time={args.end}"] + list(args.set)
    # The binary's and the scene's bytes, not only the version: two builds of one commit with
    # uncommitted changes carry the same version string.
    made_with = {"sets": sets, "slosh": slosh_version(args.slosh), "slosh_sha256": args.slosh_sha256, "scene_sha256": args.scene_sha256}
    marker = os.path.join(out, "report-run.json")  # what the run was made with, for --reuse
    if args.reuse and all(os.path.exists(os.path.join(out, f)) for f in ("summary.json", "probes.csv", "report-run.json")):
        with open(path) as f:
            s = json.load(f)
        with open(marker) as f:
            same = json.load(f) == made_with
        if s.get("completed") and same:
            print(f"reusing {out} (--reuse)", flush=True)
            s["exit_status"] = 0
            return s
    for stale in ("summary.json", "probes.csv", "report-run.json"):
        if os.path.exists(os.path.join(out, stale)):
            os.remove(os.path.join(out, stale))
    cmd = [args.slosh, "run", SCENE, "--out", out, "-q"] + [a for v in sets for a in ("--set", v)]
    if args.threads:
        cmd += ["--threads", str(args.threads)]
    print("running:", " ".join(cmd), flush=True)
    rc = subprocess.call(cmd)
    # A study is one binary's: a rebuild while it runs would mix two in one table.
    if sha256(args.slosh) != args.slosh_sha256 or sha256(SCENE) != args.scene_sha256:
        sys.exit(f"{args.slosh} or {SCENE} changed while the study ran; run it again")
    # 0: completed; 3: stopped early with readable output (a lost particle, a collapsed step).
    if rc not in (0, 3) or not os.path.exists(path):
        sys.exit(f"{out}: slosh run failed (exit {rc}); its message is above")
    with open(marker, "w") as f:
        json.dump(made_with, f)
    with open(path) as f:
        s = json.load(f)
    s["exit_status"] = rc
    return s


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(ROOT, "runs", "dambreak-report"))
    ap.add_argument("--l0", default="0.05,0.034375,0.025",
                    help="comma-separated particle spacings, m (the defaults seed the 0.55 m column in 11, 16 and 22 whole rows)")
    ap.add_argument("--end", type=float, default=2.0, help="s, the runs' end time")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a scene override passed to every run (as slosh run --set), e.g. model.gamma=0.05; repeatable")
    ap.add_argument("--slosh", default=os.path.join(ROOT, "build", "release", "slosh"))
    ap.add_argument("--data", default=DATA, help="the measured data (measurements.dat)")
    ap.add_argument("--quick", action="store_true", help="l0 = 0.05 m to 0.8 s: a smoke test of the tool")
    ap.add_argument("--reuse", action="store_true",
                    help="keep a completed run already in DIR made by the same slosh with the same l0, end time and --set")
    args = ap.parse_args()
    if args.quick:
        args.l0, args.end = "0.05", 0.8
    for v in args.set:
        if v.split("=", 1)[0].strip() in ("simulation.l0", "simulation.end_time"):
            sys.exit(f"--set {v}: the study sets l0 and the end time itself; use --l0 and --end")
    try:
        l0s = [float(v) for v in args.l0.split(",")]
    except ValueError:
        sys.exit(f"--l0 {args.l0}: expected comma-separated spacings in m, such as 0.05,0.034375")
    if not l0s or any(not (0 < v < 0.2) for v in l0s):
        sys.exit(f"--l0 {args.l0}: each spacing must lie in (0, 0.2) m (the water column is 0.55 m deep)")
    if not (args.end > AFTER_START):
        sys.exit(f"--end {args.end}: must be after {AFTER_START} s (the impact on the box lasts until then)")
    if not os.path.exists(args.data):
        sys.exit(f"{args.data}: the measured data is missing (pass --data FILE)")
    if not os.path.exists(args.slosh):
        sys.exit(f"{args.slosh}: no slosh binary (build it: cmake --preset release && cmake --build --preset release)")
    os.environ.setdefault("OMP_WAIT_POLICY", "passive")
    os.makedirs(args.out, exist_ok=True)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    args.slosh_sha256, args.scene_sha256 = sha256(args.slosh), sha256(SCENE)
    exp = read_experiment(args.data)
    results = []
    for l0 in sorted(l0s, reverse=True):
        out = os.path.join(args.out, f"l0-{l0:g}")
        s = run(args, l0, out)
        grid, fs, fe, m = compare(read_run(out), exp, args.end)
        results.append({"l0": l0, "summary": s, "grid": grid, "sim": fs, "exp": fe, "metrics": m})

    rows = []
    for r in results:
        s, m = r["summary"], r["metrics"]
        bounds = s.get("dt_bound_steps", {})
        row = {"l0": r["l0"], "particles": s["particles"], "steps": s["steps"], "wall_time_s": round(s["wall_time_s"], 1),
               "us_per_particle_step": round(s["wall_time_s"] * 1e6 / max(1, s["particles"] * s["steps"]), 2),
               "lost": s["particles_lost"], "completed": s["completed"],
               "water_volume_ratio": round(s["particles"] * r["l0"] ** 3 / COLUMN_M3, 4),
               "guard_pushed_out": s.get("guard", {}).get("pushed_out", 0),
               "steps_bound_by_output": bounds.get("output", 0), "ran_to_s": round(m["ran_to_s"], 3)}
        for p in PRESSURES:
            row[f"{p}_arrival_s"] = round(m[p]["arrival_s"], 3)
            row[f"{p}_peak_kpa"] = round(m[p]["peak_pa"] / 1e3, 2)
            row[f"{p}_impulse_pa_s"] = round(m[p]["impulse_pa_s"], 0)
            row[f"{p}_after_mean_pa"] = round(m[p]["after_mean_pa"], 0)
            row[f"{p}_nan_fraction"] = round(m[p]["nan_fraction"], 3)
        for h in HEIGHTS:
            row[f"{h}_rms_mm"] = round(m[h]["rms_mm"], 1)
            row[f"{h}_wet_s"] = round(m[h]["wet_s"], 3)
            row[f"{h}_nan_fraction"] = round(m[h]["nan_fraction"], 3)
        rows.append(row)
    with open(os.path.join(args.out, "dambreak.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)

    e0 = results[0]["metrics"]
    runs_head = " | ".join(f"l0 = {r['l0']:g}" for r in results)
    sep = "|---|---|" + "---|" * len(results)
    md = ["# Dam break with an obstacle against experiment (Kleefsman et al. 2005)", "",
          f"Scene: scenarios/dambreak-obstacle-3d.toml, {args.end:g} s" + (f", with {', '.join(args.set)}" if args.set else "") +
          f". Measured data: {os.path.relpath(args.data, ROOT)}. Both records at 1 kHz, averaged over "
          f"{FILTER_S * 1e3:g} ms (centred); the experiment's pressure offsets (mean over [0, 0.3] s) removed. "
          "The G-StoP paper plots P1 and P3 (its 'P1' and 'P2') at l0 = 5 mm (5.5 million particles) over 4 s.",
          "These are differences from one experiment at coarse resolutions, not a convergence study.", "",
          "## Runs", "",
          "| l0 (m) | particles | water seeded | steps | steps bound by the probe interval | wall time (s) | us/particle-step | lost | guard pushes | ran to (s) |",
          "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        md.append(f"| {r['l0']:g} | {r['particles']} | {r['water_volume_ratio']:.3f} | {r['steps']} | {r['steps_bound_by_output']} | "
                  f"{r['wall_time_s']} | {r['us_per_particle_step']} | {r['lost']} | {r['guard_pushed_out']} | "
                  f"{r['ran_to_s']:g}{'' if r['completed'] else ' (stopped early)'} |")
    md += ["", "Water seeded: particles x l0^3 over the column's 0.675 m^3 (the depth is whole rows at the default l0, "
           "the length is rounded down, leaving a gap at the far wall). Guard pushes: particles moved back to 0.1 l0 "
           "from a wall (summary.json's guard.pushed_out). A run that stopped early has no figure (-) for a window it did "
           "not reach.", ""]
    # A sensor NaN in every row had no fluid it could see all run (dry, or buried in a wall): say so.
    for r in results:
        never = [k for k in PRESSURES + HEIGHTS if r["metrics"][k]["nan_fraction"] == 1.0]
        if never:
            md += [f"At l0 = {r['l0']:g} m {', '.join(never)} read NaN in every row the run wrote (no fluid it could see: "
                   "dry, or inside a wall); they are reported as 0.", ""]
            print(f"warning: l0 = {r['l0']:g} m: {', '.join(never)} read NaN in every row", file=sys.stderr)

    def table(title, cells, measured):
        md.extend([f"## {title}", "", f"| probe | measured | {runs_head} |", sep])
        for k in cells:
            md.append(f"| {k}{' (' + PAPER_NAME[k] + ')' if k in PAPER_NAME else ''} | {measured(k)} | " +
                      " | ".join(cells[k](r["metrics"]) for r in results) + " |")
        md.append("")

    table("Arrival: first above 1 kPa (averaged), s", {p: (lambda m, p=p: fmt(m[p]['arrival_s'], '.3f')) for p in PRESSURES},
          lambda p: f"{e0[p]['arrival_exp_s']:.3f}")
    table(f"Impulse over [{IMPACT_WINDOW[0]:g}, {IMPACT_WINDOW[1]:g}] s, Pa s (against the measured)",
          {p: (lambda m, p=p: against(m[p]['impulse_pa_s'], m[p]['impulse_exp_pa_s'], IMPULSE_FLOOR_PA_S)) for p in PRESSURES},
          lambda p: f"{e0[p]['impulse_exp_pa_s']:.0f}")
    table(f"Peak of the {FILTER_S * 1e3:g} ms average, kPa (a one-step spike at first contact can set it)",
          {p: (lambda m, p=p: fmt(m[p]['peak_pa'] / 1e3, '.1f')) for p in PRESSURES}, lambda p: f"{e0[p]['peak_exp_pa'] / 1e3:.1f}")
    table(f"Mean pressure over [{AFTER_START:g}, {args.end:g}] s, Pa (against the measured)",
          {p: (lambda m, p=p: against(m[p]['after_mean_pa'], m[p]['after_mean_exp_pa'], AFTER_FLOOR_PA)) for p in PRESSURES},
          lambda p: f"{e0[p]['after_mean_exp_pa']:.0f}")
    table(f"Water heights: rms difference over [0, {args.end:g}] s, mm", {h: (lambda m, h=h: fmt(m[h]['rms_mm'], '.1f')) for h in HEIGHTS},
          lambda h: "")
    table("Water heights: first above 2 cm, s", {h: (lambda m, h=h: fmt(m[h]['wet_s'], '.3f')) for h in HEIGHTS},
          lambda h: f"{e0[h]['wet_exp_s']:.3f}")
    with open(os.path.join(args.out, "dambreak.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    with open(os.path.join(args.out, "dambreak.json"), "w") as f:
        json.dump(finite_or_none({"end_s": args.end, "filter_s": FILTER_S, "sets": args.set, "slosh": slosh_version(args.slosh),
                                  "slosh_sha256": args.slosh_sha256, "scene_sha256": args.scene_sha256, "runs": rows,
                                  "metrics": [{"l0": r["l0"], **r["metrics"]} for r in results]}), f, indent=1)

    # Plots.
    colours = plt.cm.viridis(np.linspace(0.0, 0.8, len(results)))
    raw_grid = exp["time"] <= args.end
    for name, keys, unit, scale, title in (("pressure-time.png", FACE, "kPa", 1e-3, "pressures on the face towards the water"),
                                           ("pressure-top.png", TOP, "kPa", 1e-3, "pressures on the top"),
                                           ("height-time.png", HEIGHTS, "m", 1.0, "water heights")):
        fig, axes = plt.subplots(len(keys), 1, figsize=(8, 2.4 * len(keys)), sharex=True)
        for ax, k in zip(axes, keys):
            ax.plot(exp["time"][raw_grid], exp[k][raw_grid] * scale, color="0.7", lw=0.5, label="experiment, raw")
            ax.plot(results[0]["grid"], results[0]["exp"][k] * scale, color="black", lw=1.2, label="experiment")
            for r, c in zip(results, colours):
                shown = r["grid"] <= r["metrics"]["ran_to_s"]  # not past a run that stopped early
                ax.plot(r["grid"][shown], r["sim"][k][shown] * scale, color=c, lw=1.0, label=f"slosh l0 = {r['l0']:g} m")
            ax.set_ylabel(f"{k} ({unit})" + (f"\n{PAPER_NAME[k]}" if k in PAPER_NAME else ""))
            ax.grid(alpha=0.3)
        axes[0].legend(fontsize=8, loc="upper right")
        axes[-1].set_xlabel("t (s)")
        fig.suptitle(f"Dam break with an obstacle: {title} ({FILTER_S * 1e3:g} ms average)")
        fig.tight_layout()
        fig.savefig(os.path.join(args.out, name), dpi=110)
        plt.close(fig)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    wt = [r["summary"]["wall_time_s"] for r in results]
    for label, vals in (("P1 impulse", [abs(pct(r["metrics"]["P1"]["impulse_pa_s"], r["metrics"]["P1"]["impulse_exp_pa_s"])) / 100 for r in results]),
                        ("P3 impulse", [abs(pct(r["metrics"]["P3"]["impulse_pa_s"], r["metrics"]["P3"]["impulse_exp_pa_s"])) / 100 for r in results]),
                        ("H2 rms / 0.55 m", [r["metrics"]["H2"]["rms_mm"] / 550 for r in results]),
                        ("H4 rms / 0.55 m", [r["metrics"]["H4"]["rms_mm"] / 550 for r in results])):
        ax.loglog(wt, vals, "o-", label=label)
    for r, x in zip(results, wt):
        ax.annotate(f"l0 {r['l0']:g}", (x, r["metrics"]["H4"]["rms_mm"] / 550), fontsize=7)
    ax.set_xlabel("wall time (s)")
    ax.set_ylabel("|difference from the experiment| (fraction)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    ax.set_title("Dam break: difference from experiment against wall time")
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "error-walltime.png"), dpi=110)
    plt.close(fig)
    print("\n".join(md))
    print(f"wrote {args.out}/dambreak.md, dambreak.csv, dambreak.json, pressure-time.png, pressure-top.png, height-time.png, error-walltime.png")
    bad = [r for r in rows if r["lost"] != 0 or not r["completed"]]
    if bad:
        print(f"FAIL: {len(bad)} run(s) lost particles or stopped early", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
