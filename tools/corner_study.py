#!/usr/bin/python3
"""Wall models side by side on the paper's corner tanks (Shin & Park 2023, section 4.1).

Runs slosh for every combination of wall model x corner angle x l0 (x dimension) on
scenarios/hydrostatic-{90,45,30}-{2d,3d}.toml, with identical solver settings for every model, and
writes into DIR:
  corner-study.csv / corner-study.md  one row per run: model, angle, dimension, l0, particles, steps,
      wall_time_s, error_5s_pct (bottom-centre probe against rho g h, mean over the last 0.5 s),
      error_max_1_5s_pct (largest over t in [1, end]), error_max_smoothed_pct (the same for the
      0.1 s running mean), error_rms_1_5s_pct (rms over t in [1, end]), particles_lost, completed;
  pressure-time.png   bottom-centre pressure against time with rho g h (the paper's Fig. 10);
  pressure-depth.png  pressure against depth of every particle at the last frame (Fig. 11);
  error-l0.png        error against l0, with the observed convergence order (Fig. 8);
  error-walltime.png  error against wall time.
Usage: tools/corner_study.py [--out DIR] [--models gstop,erp] [--angles 90,45,30] [--l0 0.02,0.01]
                             [--dims 2] [--end 5] [--threads N] [--reuse]
Runs under Debian's /usr/bin/python3 (numpy, matplotlib, h5py).
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RHO, G, DEPTH = 1000.0, 9.81, 0.4
THEORY = RHO * G * DEPTH  # Pa at the floor
SMOOTHING_S = 0.1  # running-mean window for the smoothed maximum (s)
SWING_LIMIT = 0.03  # a probe sample this far off rho g h counts as missed: the 90-degree tank at rest stays within it


def probe_errors(t, p, end):
    t, p = np.asarray(t), np.asarray(p)
    # A run ends at its first step past end, so its last rows may lie just beyond it. The windows
    # start after the start's transient (1 s), or at half a shorter run.
    last = t >= end - min(0.5, 0.5 * end)
    window = t >= min(1.0, 0.5 * end)
    err_final = abs(p[last].mean() - THEORY) / THEORY
    err_max = np.max(np.abs(p[window] - THEORY)) / THEORY
    dt = np.median(np.diff(t))
    k = max(1, int(round(SMOOTHING_S / dt)))
    smooth = np.convolve(p, np.ones(k) / k, mode="same")
    inner = window & (np.arange(len(t)) >= k // 2) & (np.arange(len(t)) < len(t) - k // 2)
    err_smooth = np.max(np.abs(smooth[inner] - THEORY)) / THEORY
    # How the probe misses, beside how far: the share of samples in [1, end] s more than
    # SWING_LIMIT off, and the rms swing about its own mean over [2, end] s (isolated jumps give a
    # small share and a large maximum; a swinging field gives a large share).
    beyond = float(np.mean(np.abs(p[window] - THEORY) / THEORY > SWING_LIMIT))
    settled = t >= min(2.0, 0.5 * end)
    swing = float(np.std(p[settled]) / THEORY) if settled.any() else math.nan
    # The rms error over [1, end] s: bias and swing together, from every sample rather than the last
    # 0.5 s (whose mean can pass near zero where two errors of opposite sign cancel at one l0).
    err_rms = float(np.sqrt(np.mean((p[window] - THEORY) ** 2)) / THEORY)
    return float(err_final), float(err_max), float(err_smooth), beyond, swing, err_rms


def read_probe(run_dir):
    with open(os.path.join(run_dir, "probes.csv")) as f:
        rows = list(csv.DictReader(f))
    return [float(r["time"]) for r in rows], [float(r["bottom_centre"]) for r in rows]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(ROOT, "runs", "corner-study"))
    ap.add_argument("--slosh", default=os.path.join(ROOT, "build", "release", "slosh"))
    ap.add_argument("--models", default="gstop,erp")
    ap.add_argument("--angles", default="90,45,30")
    ap.add_argument("--l0", default="0.02,0.01,0.005")
    ap.add_argument("--dims", default="2")
    ap.add_argument("--stamps", default="layered", help="G-StoP stamp variants to run (layered,paper); ERP has none")
    ap.add_argument("--end", type=float, default=5.0)
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a scene setting for every run (as slosh run --set), e.g. model.shifting_coefficient=2; repeatable")
    ap.add_argument("--reuse", action="store_true",
                    help="keep a run whose folder already holds a completed summary.json (from an earlier call with the same settings)")
    args = ap.parse_args()
    os.environ.setdefault("OMP_WAIT_POLICY", "passive")
    os.makedirs(args.out, exist_ok=True)
    rows, series = [], {}
    if not args.end > 0:
        ap.error(f"--end {args.end:g}: give a positive end time in seconds")
    for dim in [int(d) for d in args.dims.split(",")]:
        for angle in [int(a) for a in args.angles.split(",")]:
            if not os.path.isfile(os.path.join(ROOT, "scenarios", f"hydrostatic-{angle}-{dim}d.toml")):
                ap.error(f"--angles {angle} with --dims {dim}: no scenarios/hydrostatic-{angle}-{dim}d.toml (the corner tanks are 90, 45 and 30 degrees)")
            for model, stamp in [(m, st) for m in args.models.split(",") for st in
                                 (args.stamps.split(",") if m == "gstop" else ["-"])]:
                label = model if stamp in ("-", "layered") else f"{model}-{stamp}"
                for l0 in [float(x) for x in args.l0.split(",")]:
                    scene = os.path.join(ROOT, "scenarios", f"hydrostatic-{angle}-{dim}d.toml")
                    run_dir = os.path.join(args.out, f"{label}-{angle}-{dim}d-l0-{l0:g}")
                    cmd = [args.slosh, "run", scene, "--out", run_dir, "-q", "--set", f"simulation.wall_model={model}",
                           "--set", f"simulation.l0={l0}", "--set", f"simulation.end_time={args.end}"]
                    if stamp != "-":
                        cmd += ["--set", f"model.stamp={stamp}"]
                    if args.threads:
                        cmd += ["--threads", str(args.threads)]
                    for kv in args.set:
                        cmd += ["--set", kv]
                    summary_path = os.path.join(run_dir, "summary.json")
                    reused = False
                    if args.reuse and os.path.exists(summary_path):
                        with open(summary_path) as f:
                            reused = json.load(f).get("completed", False)
                    if reused:
                        print("reusing:", run_dir, flush=True)
                        rc = 0
                    else:
                        print("running:", " ".join(cmd), flush=True)
                        rc = subprocess.call(cmd)
                    with open(os.path.join(run_dir, "summary.json")) as f:
                        s = json.load(f)
                    t, p = read_probe(run_dir)
                    err_final, err_max, err_smooth, beyond, swing, err_rms = probe_errors(t, p, args.end) if s["completed"] else (math.nan,) * 6
                    rows.append({"model": label, "angle": angle, "dimension": dim, "l0": l0, "particles": s["particles"],
                                 "steps": s["steps"], "wall_time_s": round(s["wall_time_s"], 2),
                                 "error_5s_pct": round(100 * err_final, 3), "error_max_1_5s_pct": round(100 * err_max, 3),
                                 "error_max_smoothed_pct": round(100 * err_smooth, 3), "error_rms_1_5s_pct": round(100 * err_rms, 3),
                                 "samples_beyond_3pct_pct": round(100 * beyond, 1), "swing_rms_2_5s_pct": round(100 * swing, 2),
                                 "particles_lost": s["particles_lost"], "completed": s["completed"], "exit_status": rc,
                                 "run": run_dir})
                    series[(label, angle, dim, l0)] = (t, p, run_dir)
                    print("  ", {k: v for k, v in rows[-1].items() if k != "run"}, flush=True)
    keys = [k for k in rows[0] if k != "run"]
    with open(os.path.join(args.out, "corner-study.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    orders = []
    with open(os.path.join(args.out, "corner-study.md"), "w") as f:
        # The column names keep the default run's windows (5 s); the text gives the ones used.
        f.write(f"Bottom-centre pressure against rho g h = {THEORY:.0f} Pa; error_5s: mean over the last "
                f"{min(0.5, 0.5 * args.end):g} s; error_max and error_rms: over t in [{min(1.0, 0.5 * args.end):g}, {args.end:g}] s "
                f"(raw samples, and a {SMOOTHING_S:g} s running mean); swing_rms: over [{min(2.0, 0.5 * args.end):g}, {args.end:g}] s.\n\n")
        f.write("| " + " | ".join(keys) + " |\n|" + "---|" * len(keys) + "\n")
        for r in rows:
            f.write("| " + " | ".join(str(r[k]) for k in keys) + " |\n")
        for (model, angle, dim) in sorted({(r["model"], r["angle"], r["dimension"]) for r in rows}):
            for metric in ("error_5s_pct", "error_rms_1_5s_pct"):
                pts = [(r["l0"], r[metric]) for r in rows
                       if (r["model"], r["angle"], r["dimension"]) == (model, angle, dim) and r[metric] > 0]
                if len(pts) >= 3:
                    x, y = np.log([q[0] for q in pts]), np.log([q[1] for q in pts])
                    order = float(np.polyfit(x, y, 1)[0])
                    if metric == "error_5s_pct":
                        orders.append((model, angle, dim, order))
                    f.write(f"\nObserved convergence order of {metric}, {model}, {angle} deg, {dim}D: {order:.2f}\n")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(8, 4.5))
        finest = min(float(x) for x in args.l0.split(","))
        for (model, angle, dim, l0), (t, p, _) in series.items():
            if l0 == finest:
                ax.plot(t, p, lw=0.8, label=f"{model} {angle} deg {dim}D")
        ax.axhline(THEORY, color="k", ls="--", lw=1, label="rho g h")
        ax.set(xlabel="time (s)", ylabel="bottom-centre pressure (Pa)", ylim=(0.8 * THEORY, 1.2 * THEORY),
               title=f"l0 = {finest:g} m")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(os.path.join(args.out, "pressure-time.png"), dpi=110)
        plt.close(fig)
        try:
            import h5py
            fig, ax = plt.subplots(figsize=(7, 5))
            for (model, angle, dim, l0), (_, _, run_dir) in series.items():
                if l0 != finest:
                    continue
                with h5py.File(os.path.join(run_dir, "frames.h5"), "r") as h:
                    last = sorted(h["frames"].keys())[-1]
                    pos, pres = h["frames"][last]["position"][:], h["frames"][last]["pressure"][:]
                depth = DEPTH - pos[:, dim - 1]
                ax.plot(depth, pres, ".", ms=1, label=f"{model} {angle} deg {dim}D")
            ax.plot([0, DEPTH], [0, THEORY], "k--", lw=1, label="rho g depth")
            ax.set(xlabel="depth (m)", ylabel="pressure (Pa)", title=f"all particles, last frame, l0 = {finest:g} m")
            ax.legend(fontsize=8, markerscale=8)
            ax.grid(alpha=0.3)
            fig.tight_layout()
            fig.savefig(os.path.join(args.out, "pressure-depth.png"), dpi=110)
            plt.close(fig)
        except ImportError:
            print("h5py missing: no pressure-depth figure", file=sys.stderr)
        for xkey, fname, xlabel in (("l0", "error-l0.png", "l0 (m)"), ("wall_time_s", "error-walltime.png", "wall time (s)")):
            fig, ax = plt.subplots(figsize=(6, 4.5))
            for key in sorted({(r["model"], r["angle"], r["dimension"]) for r in rows}):
                sel = [r for r in rows if (r["model"], r["angle"], r["dimension"]) == key and r["error_5s_pct"] > 0]
                ax.loglog([r[xkey] for r in sel], [r["error_5s_pct"] for r in sel], "o-", label=f"{key[0]} {key[1]} deg {key[2]}D")
            ax.set(xlabel=xlabel, ylabel="error at end (%)")
            ax.grid(alpha=0.3, which="both")
            ax.legend(fontsize=8)
            fig.tight_layout()
            fig.savefig(os.path.join(args.out, fname), dpi=110)
            plt.close(fig)
    except ImportError:
        print("matplotlib missing: no figures (tools/install-deps.sh installs python3-matplotlib)", file=sys.stderr)
    print(open(os.path.join(args.out, "corner-study.md")).read())
    return 0 if all(r["completed"] and r["particles_lost"] == 0 for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
