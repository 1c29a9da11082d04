#!/usr/bin/python3
"""The speed figures of issue #7, each measured the same way every time.

  per-step   2D hydrostatic tank (scenarios/hydrostatic-90-2d.toml) at l0 = 2.5 mm (38,400 particles),
             a fixed number of steps, at 1 and 2 threads: microseconds per particle-step (median of
             --repeat runs, the two thread counts alternating so both see the same machine), the
             2-thread speed-up as the ratio of the medians, and the phase split of the 2-thread run.
  growth     the same tank at l0 = 5, 2.5 and 1.25 mm (9,600 / 38,400 / 153,600 particles), same
             number of steps, 2 threads: us per particle-step and PPE iterations against the
             smallest; the growth of each from 10k to 160k particles.
  glass      scenarios/wine-glass.toml at its default l0, a short stretch of the motion: the wall
             pass (wall queries + wall terms + guard) as a fraction of the step.
  memory     the 3D tank (scenarios/hydrostatic-90-3d.toml) at l0 = 0.01 m, a few steps, under
             /usr/bin/time -v: peak resident memory per particle.
Each run starts from the scene's initial state: the steps measured are the first ones of a tank at
rest with hydrostatic initial pressure (the PPE's warm start is good; a sloshing tank needs a few
more iterations). Writes DIR/speed-figures.json and DIR/speed-figures.md.

Usage: tools/speed_figures.py [--out DIR] [--slosh PATH] [--repeat N] [--steps N] [--only per-step,growth,glass,memory]
Runs under /usr/bin/python3; exports OMP_WAIT_POLICY=passive unless set.
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# The 2D tank's time step is C l0 / sqrt(2 g H) (H = 0.4 m, C = 0.2) while the water is at rest:
# 1.785e-4 s at l0 = 2.5 mm. end_time = steps * dt(l0) gives the same number of steps at every l0.
DT_PER_L0 = 0.2 / (2 * 9.81 * 0.4) ** 0.5  # s per m of l0
WALL_PHASES = ("wall_queries", "wall_terms", "guard")


def run(args, scene, out, sets, threads, timed=False):
    cmd = [args.slosh, "run", os.path.join(ROOT, "scenarios", scene), "--out", out, "-q", "--threads", str(threads)]
    for s in sets:
        cmd += ["--set", s]
    if timed:
        cmd = ["/usr/bin/time", "-v"] + cmd
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        sys.exit(f"speed_figures: {' '.join(cmd)} failed ({res.returncode}):\n{res.stderr[-2000:]}")
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    if timed:
        m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", res.stderr)
        summary["max_rss_kb"] = int(m.group(1)) if m else None
    return summary


def split(summary):
    ph = dict(summary["phase_seconds"])
    ph.pop("output", None)
    total = sum(ph.values())
    return {k: v / total for k, v in ph.items()} if total > 0 else {}


def tank_sets(l0, steps):
    return [f"simulation.l0={l0}", f"simulation.end_time={steps * DT_PER_L0 * l0:.9g}"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(ROOT, "runs", "speed-figures"))
    ap.add_argument("--slosh", default=os.path.join(ROOT, "build", "release", "slosh"))
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--steps", type=int, default=150)
    ap.add_argument("--only", default="per-step,growth,glass,memory")
    args = ap.parse_args()
    os.environ.setdefault("OMP_WAIT_POLICY", "passive")
    os.makedirs(args.out, exist_ok=True)
    only = set(args.only.split(","))
    fig = {"steps": args.steps, "repeat": args.repeat}
    md = ["# Speed figures (tools/speed_figures.py)", ""]

    if "per-step" in only:
        us = {1: [], 2: []}
        last = {}
        for r in range(args.repeat):
            for t in (1, 2):
                s = run(args, "hydrostatic-90-2d.toml", os.path.join(args.out, f"step-t{t}-{r}"), tank_sets(0.0025, args.steps), t)
                us[t].append(s["us_per_particle_step"])
                last[t] = s
        med = {t: statistics.median(v) for t, v in us.items()}
        fig["per_step"] = {"particles": last[2]["particles"], "steps": last[2]["steps"], "us_1_thread": us[1], "us_2_threads": us[2],
                           "median_us_1_thread": med[1], "median_us_2_threads": med[2], "speedup": med[1] / med[2],
                           "ppe_iterations_mean": last[2]["ppe_iterations_mean"], "split_2_threads": split(last[2])}
        md += ["## 2D tank, l0 = 2.5 mm", "",
               f"{last[2]['particles']} particles, {last[2]['steps']} steps, {args.repeat} runs per thread count.", "",
               "| threads | us/particle-step (median) | runs |", "|---|---|---|",
               f"| 1 | {med[1]:.3f} | {', '.join(f'{x:.3f}' for x in us[1])} |",
               f"| 2 | {med[2]:.3f} | {', '.join(f'{x:.3f}' for x in us[2])} |", "",
               f"Two threads against one: {med[1] / med[2]:.2f}x. PPE iterations (mean): {last[2]['ppe_iterations_mean']:.1f}.", "",
               "Split (2 threads): " + ", ".join(f"{k} {100 * v:.1f} %" for k, v in sorted(split(last[2]).items(), key=lambda kv: -kv[1])), ""]

    if "growth" in only:
        rows = []
        for l0 in (0.005, 0.0025, 0.00125):
            s = run(args, "hydrostatic-90-2d.toml", os.path.join(args.out, f"growth-{l0}"), tank_sets(l0, args.steps), 2)
            rows.append({"l0": l0, "particles": s["particles"], "steps": s["steps"], "us": s["us_per_particle_step"],
                         "ppe_iterations_mean": s["ppe_iterations_mean"], "split": split(s)})
        fig["growth"] = {"rows": rows, "us_growth": rows[-1]["us"] / rows[0]["us"],
                         "ppe_iteration_growth": rows[-1]["ppe_iterations_mean"] / rows[0]["ppe_iterations_mean"]}
        md += ["## Cost growth, 2 threads", "", "| l0 (m) | particles | steps | us/particle-step | PPE iterations | PPE share |", "|---|---|---|---|---|---|"]
        for r in rows:
            ppe = r["split"].get("ppe_solve", 0) + r["split"].get("ppe_setup", 0) + r["split"].get("ppe_assembly", 0)
            md.append(f"| {r['l0']} | {r['particles']} | {r['steps']} | {r['us']:.3f} | {r['ppe_iterations_mean']:.1f} | {100 * ppe:.1f} % |")
        md += ["", f"From {rows[0]['particles']} to {rows[-1]['particles']} particles: us/particle-step x{fig['growth']['us_growth']:.2f}, "
               f"PPE iterations x{fig['growth']['ppe_iteration_growth']:.2f}.", ""]

    if "glass" in only:
        s = run(args, "wine-glass.toml", os.path.join(args.out, "glass"), ["simulation.end_time=0.1"], 2)
        sp = split(s)
        wall = sum(sp.get(k, 0) for k in WALL_PHASES)
        fig["glass"] = {"particles": s["particles"], "steps": s["steps"], "us": s["us_per_particle_step"], "wall_share": wall, "split": sp,
                        "wall_queries": s["wall_queries"], "wall_queries_skipped": s["wall_queries_skipped"]}
        md += ["## Wine glass, default l0, first 0.1 s, 2 threads", "",
               f"{s['particles']} particles, {s['steps']} steps, {s['us_per_particle_step']:.2f} us/particle-step; wall pass "
               f"(queries {100 * sp.get('wall_queries', 0):.1f} %, terms {100 * sp.get('wall_terms', 0):.1f} %, guard "
               f"{100 * sp.get('guard', 0):.1f} %): **{100 * wall:.1f} %** of the step; {s['wall_queries']} queries, "
               f"{s['wall_queries_skipped']} skipped by the far-particle bound.", ""]

    if "memory" in only:
        s = run(args, "hydrostatic-90-3d.toml", os.path.join(args.out, "memory-3d"), ["simulation.l0=0.01", "simulation.end_time=0.005"], 2, timed=True)
        per = s["max_rss_kb"] * 1024 / s["particles"] if s.get("max_rss_kb") else None
        fig["memory"] = {"particles": s["particles"], "max_rss_kb": s["max_rss_kb"], "bytes_per_particle": per}
        md += ["## Peak memory, 3D tank, l0 = 0.01 m", "",
               f"{s['particles']} particles, peak resident {s['max_rss_kb'] / 1024:.1f} MiB: **{per:.0f} bytes per particle** "
               "(the whole process: program, libraries and buffers).", ""]

    with open(os.path.join(args.out, "speed-figures.json"), "w") as f:
        json.dump(fig, f, indent=2)
    with open(os.path.join(args.out, "speed-figures.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    print("\n".join(md))


if __name__ == "__main__":
    main()
