#!/usr/bin/python3
"""Speed against error (issue #7): what each resolution costs and what it buys.

Runs slosh on two cases at several resolutions (and, with --threads, at several thread counts):
  hydrostatic:    scenarios/hydrostatic-90-2d.toml; error = error_final of tools/hydrostatic_report.py,
                  the bottom-centre probe's mean over the last 0.5 s against rho g h;
  sloshing-free:  scenarios/sloshing-free-2d.toml; error = the relative error of the first-mode period
                  of the right-wall gauge against T1 = 2 pi / omega1, omega1^2 = g k tanh(k h), measured
                  as tools/sloshing_report.py measures it (upward zero crossings after 0.2 s, the third mode averaged out).
Writes into DIR:
  speed.csv, speed.json  one row per run: case, l0, particles, steps, threads, wall time, us per
                         particle-step, PPE iterations (mean), error, completed, and the phase split
                         (fraction of the step time, from summary.json's phase_seconds);
  speed.md               the table, the observed convergence order (slope of log error against log l0),
                         the cost growth exponent (slope of log wall time against log particles), the
                         speed-up of each thread count over the first, and the phase split per run;
  hydrostatic-pareto.png, sloshing-free-pareto.png   error against wall time, log-log, labelled by l0.
The full default (hydrostatic down to l0 = 0.0025 m for 5 s, sloshing down to 0.0025 m for 6 s) takes
hours on two cores; --end-time and the l0 lists shorten it; --quick is the CI smoke test (< 1 min).

Usage: tools/speed_report.py [--out DIR] [--slosh PATH] [--hydrostatic-l0 0.02,0.01,0.005,0.0025]
                             [--sloshing-l0 0.01,0.005,0.0025] [--end-time S] [--hydrostatic-end S]
                             [--sloshing-end S] [--threads 1,2] [--quick]
Runs under Debian's /usr/bin/python3 (numpy, matplotlib).
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys

import numpy as np

TOOLS = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(TOOLS)
sys.path.insert(0, TOOLS)
import hydrostatic_report  # noqa: E402  (error_final: evaluate())
import sloshing_report  # noqa: E402  (T1, probes(), first_mode_period())

# The phases of summary.json's phase_seconds that make up a step ("output" is the writer's, not
# the step's; the split is of the step time, as in hydrostatic_report.py).
STEP_PHASES = ["reorder", "neighbours", "wall_queries", "wall_terms", "explicit", "collision", "operators", "ppe_assembly", "ppe_setup",
               "ppe_solve", "correction", "guard", "checks"]

# hydrostatic_report.evaluate() also computes error_max over [1 s, end]: the window needs probe
# samples past 1 s (the run's last step ends just short of or at end, and samples come every 0.01 s).
HYDROSTATIC_MIN_END = 1.1  # s
# --quick: two coarse resolutions per case (a slope needs two) and short runs: the hydrostatic tank
# for 1.5 s, the sloshing tank for 2.5 s, long enough for two upward crossings (T1 = 0.93 s) after
# the 0.2 s start. Their errors test the tool, not the method: at l0 = 0.02 m the sloshing tank is
# 7 particles deep and its 1 cm initial tilt is half a spacing.
QUICK = {"hydrostatic": ([0.04, 0.02], 1.5), "sloshing-free": ([0.02, 0.01], 2.5)}
FULL = {"hydrostatic": ([0.02, 0.01, 0.005, 0.0025], 5.0), "sloshing-free": ([0.01, 0.005, 0.0025], 6.0)}
SCENES = {"hydrostatic": "hydrostatic-90-2d", "sloshing-free": "sloshing-free-2d"}


def hydrostatic_error(run_dir, end):
    """error_final of tools/hydrostatic_report.py: |mean of the probe over [end - 0.5, end] - rho g h| / rho g h."""
    mean_final, err_final, _, _, _ = hydrostatic_report.evaluate(run_dir, end)
    return err_final, f"P = {mean_final:.1f} Pa (rho g h = {hydrostatic_report.THEORY:.0f} Pa)"


def sloshing_error(run_dir, end):
    """The free-oscillation period as tools/sloshing_report.py measures it (its step 1), against T1."""
    p = sloshing_report.probes(run_dir)
    t, e = p["time"], p["gauge_right"]
    e = e - np.nanmean(e[t > 0.5])
    period, periods = sloshing_report.first_mode_period(t, e)
    T1 = sloshing_report.T1
    return abs(period - T1) / T1, f"T = {period:.4f} s over {periods} periods (T1 = {T1:.4f} s)"


ERRORS = {"hydrostatic": hydrostatic_error, "sloshing-free": sloshing_error}
ERROR_NAMES = {"hydrostatic": "bottom pressure, mean over the last 0.5 s, against rho g h",
               "sloshing-free": "first-mode period against T1"}


def run_case(args, case, l0, end, threads):
    tag = f"{case}-l0-{l0:g}" + (f"-threads-{threads}" if threads else "")
    run_dir = os.path.join(args.out, tag)
    cmd = [args.slosh, "run", os.path.join(ROOT, "scenarios", SCENES[case] + ".toml"), "--out", run_dir, "-q",
           "--set", f"simulation.l0={l0}", "--set", f"simulation.end_time={end}"]
    env = dict(os.environ)
    if threads:
        cmd += ["--threads", str(threads)]
        env["OMP_NUM_THREADS"] = str(threads)
    print("running:", " ".join(cmd), flush=True)
    rc = subprocess.call(cmd, env=env)
    with open(os.path.join(run_dir, "summary.json")) as f:
        s = json.load(f)
    try:
        error, measured = ERRORS[case](run_dir, end)
    except (ValueError, IndexError, KeyError, ZeroDivisionError) as e:  # a run stopped too early to measure
        error, measured = float("nan"), f"not measurable: {e}"
    ph = s["phase_seconds"]
    step_total = sum(ph[k] for k in STEP_PHASES)
    row = {"case": case, "l0_m": l0, "particles": s["particles"], "steps": s["steps"], "threads": s["threads"],
           "end_time_s": end, "wall_time_s": s["wall_time_s"], "us_per_particle_step": s["us_per_particle_step"],
           "ppe_iterations_mean": s["ppe_iterations_mean"], "error": error, "measured": measured,
           "particles_lost": s["particles_lost"], "completed": s["completed"], "exit_status": rc}
    for k in STEP_PHASES:
        row["split_" + k] = ph[k] / step_total if step_total > 0 else float("nan")
    row["output_s"] = ph["output"]
    print(f"  {case} l0={l0:g} threads={s['threads']}: {s['particles']} particles, {s['steps']} steps, "
          f"{s['wall_time_s']:.1f} s, error {100 * error:.3g} %", flush=True)
    return row


def slope(x, y):
    """Least-squares slope of log y against log x; None when fewer than two usable points."""
    pts = [(math.log(a), math.log(b)) for a, b in zip(x, y) if a > 0 and b > 0 and math.isfinite(a) and math.isfinite(b)]
    if len(pts) < 2 or len({p[0] for p in pts}) < 2:
        return None
    return float(np.polyfit([p[0] for p in pts], [p[1] for p in pts], 1)[0])


def fmt(v, digits=4):
    if v is None:
        return "n/a"
    if isinstance(v, float):
        return "n/a" if not math.isfinite(v) else f"{v:.{digits}g}"
    return str(v)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(ROOT, "runs", "speed-report"))
    ap.add_argument("--slosh", default=os.path.join(ROOT, "build", "release", "slosh"))
    ap.add_argument("--hydrostatic-l0", help="comma-separated l0 list (m) of the hydrostatic tank")
    ap.add_argument("--sloshing-l0", help="comma-separated l0 list (m) of the free-sloshing tank")
    ap.add_argument("--end-time", type=float, help="end time (s) of both cases")
    ap.add_argument("--hydrostatic-end", type=float, help=f"end time (s) of the hydrostatic tank (>= {HYDROSTATIC_MIN_END:g})")
    ap.add_argument("--sloshing-end", type=float, help="end time (s) of the free-sloshing tank")
    ap.add_argument("--threads", default="", help="comma-separated thread counts, each case run at each (e.g. 1,2)")
    ap.add_argument("--quick", action="store_true", help="coarse l0 and short runs: the CI smoke test")
    args = ap.parse_args()
    os.environ.setdefault("OMP_WAIT_POLICY", "passive")
    os.makedirs(args.out, exist_ok=True)

    plan = dict(QUICK if args.quick else FULL)
    for case, given in (("hydrostatic", args.hydrostatic_l0), ("sloshing-free", args.sloshing_l0)):
        if given:
            plan[case] = ([float(v) for v in given.split(",")], plan[case][1])
    for case, given in (("hydrostatic", args.hydrostatic_end), ("sloshing-free", args.sloshing_end)):
        end = given if given is not None else args.end_time
        if end is not None:
            plan[case] = (plan[case][0], end)
    if plan["hydrostatic"][1] < HYDROSTATIC_MIN_END:
        ap.error(f"the hydrostatic error windows of tools/hydrostatic_report.py need an end time of at least {HYDROSTATIC_MIN_END:g} s")
    thread_counts = [int(v) for v in args.threads.split(",") if v] or [0]

    rows = []
    for case, (l0s, end) in plan.items():
        for threads in thread_counts:
            for l0 in sorted(l0s, reverse=True):
                rows.append(run_case(args, case, l0, end, threads))

    keys = list(rows[0].keys())
    with open(os.path.join(args.out, "speed.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    with open(os.path.join(args.out, "speed.json"), "w") as f:
        json.dump(rows, f, indent=1)

    fits = {}
    md = ["# Speed against error", "",
          "Made by `tools/speed_report.py`" + (" --quick" if args.quick else "") + ". The wall time is the whole run's "
          "(slosh's summary.json); us per particle-step is wall time / (steps x particles). Timings from a shared "
          "machine are only comparable within one report.", ""]
    for case in plan:
        cr = [r for r in rows if r["case"] == case]
        md += [f"## {case} ({SCENES[case]}, {plan[case][1]:g} s)", "", f"Error: {ERROR_NAMES[case]}.", "",
               "| l0 (m) | particles | steps | threads | wall time (s) | us / particle-step | PPE it. mean | error | measured | completed |",
               "|---|---|---|---|---|---|---|---|---|---|"]
        for r in cr:
            md.append(f"| {r['l0_m']:g} | {r['particles']} | {r['steps']} | {r['threads']} | {r['wall_time_s']:.2f} | "
                      f"{r['us_per_particle_step']:.3g} | {r['ppe_iterations_mean']:.1f} | {fmt(100 * r['error'], 3)}{' %' if math.isfinite(r['error']) else ''} | "
                      f"{r['measured']} | {r['completed']} |")
        md.append("")
        for threads in sorted({r["threads"] for r in cr}):
            tr = [r for r in cr if r["threads"] == threads]
            order = slope([r["l0_m"] for r in tr], [r["error"] for r in tr])
            growth = slope([r["particles"] for r in tr], [r["wall_time_s"] for r in tr])
            fits[f"{case}/threads:{threads}"] = {"convergence_order": order, "cost_exponent": growth}
            md.append(f"- {threads} thread(s): observed convergence order (slope of log error against log l0) "
                      f"**{fmt(order, 3)}**; cost growth exponent (slope of log wall time against log particles) "
                      f"**{fmt(growth, 3)}**.")
        counts = sorted({r["threads"] for r in cr})
        if len(counts) > 1:
            base = {r["l0_m"]: r["wall_time_s"] for r in cr if r["threads"] == counts[0]}
            for threads in counts[1:]:
                ups = [f"l0 = {r['l0_m']:g}: {base[r['l0_m']] / r['wall_time_s']:.2f}x" for r in cr
                       if r["threads"] == threads and r["l0_m"] in base and r["wall_time_s"] > 0]
                md.append(f"- Speed-up of {threads} threads over {counts[0]}: " + ", ".join(ups) + ".")
        md += ["", "Phase split (fraction of the step time):", "",
               "| l0 (m) | threads | " + " | ".join(STEP_PHASES) + " |", "|---|---|" + "---|" * len(STEP_PHASES)]
        for r in cr:
            md.append(f"| {r['l0_m']:g} | {r['threads']} | " + " | ".join(fmt(r["split_" + k], 3) for k in STEP_PHASES) + " |")
        md.append("")
    with open(os.path.join(args.out, "speed.md"), "w") as f:
        f.write("\n".join(md))
    with open(os.path.join(args.out, "speed-fits.json"), "w") as f:
        json.dump(fits, f, indent=1)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    for case in plan:
        cr = [r for r in rows if r["case"] == case]
        fig, ax = plt.subplots(figsize=(6.5, 4.5))
        for threads in sorted({r["threads"] for r in cr}):
            tr = [r for r in cr if r["threads"] == threads and r["error"] > 0 and math.isfinite(r["error"])]
            ax.loglog([r["wall_time_s"] for r in tr], [r["error"] for r in tr], "o-", label=f"{threads} thread(s)")
            for r in tr:
                ax.annotate(f"l0 = {r['l0_m']:g}", (r["wall_time_s"], r["error"]), textcoords="offset points", xytext=(5, 4),
                            fontsize=8)
        ax.margins(0.15)  # room for the l0 labels at the ends
        ax.set_xlabel("wall time (s)")
        ax.set_ylabel("relative error")
        ax.set_title(f"{case}: error against wall time")
        ax.grid(alpha=0.3, which="both")
        ax.legend()
        fig.tight_layout()
        fig.savefig(os.path.join(args.out, f"{case}-pareto.png"), dpi=110)
        plt.close(fig)
    print("\n".join(md))
    return 0 if all(r["completed"] and r["particles_lost"] == 0 for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
