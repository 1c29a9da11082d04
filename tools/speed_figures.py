#!/usr/bin/python3
"""The speed figures of issue #7, each measured the same way every time.

  per-step   2D hydrostatic tank (scenarios/hydrostatic-90-2d.toml) at l0 = 2.5 mm (38,400 particles),
             a fixed number of steps, at 1 and 2 threads: microseconds per particle-step (median of
             --repeat runs, the two thread counts alternating so both see the same machine), the
             2-thread speed-up as the ratio of the medians, as the median of each round's own
             ratio and as the ratio of the fastest runs, and the phase split of the 2-thread run.
             --pinned N adds one-thread runs held on each of CPUs 0..N-1 (taskset), in the same
             rounds: the cores of a shared or virtual machine need not run at one speed.
             --baseline PATH runs another slosh binary (the code before a change) in the same
             rounds, the two binaries taking turns to go first, and compares their medians (the
             glass section too).
  growth     the same tank at l0 = 5, 2.5 and 1.25 mm (9,600 / 38,400 / 153,600 particles), same
             number of steps, 2 threads, --repeat runs per size (sizes alternating, medians): us per
             particle-step and PPE iterations against the smallest; the growth of each from 10k to
             160k particles.
  glass      scenarios/wine-glass.toml at its default l0, a short stretch of the motion: the wall
             pass (wall queries + wall terms + guard) as a fraction of the step (the sum of
             summary.json's phases less output, whose cost is the scene's probe and frame rate).
  terms      the per-step tank with each optional physics term switched off in turn (viscosity,
             artificial viscosity, collision) and all three off, 2 threads, the variants alternating:
             us per particle-step against the run with every term on ("a scene pays only for what
             it turns on").
  memory     the 3D tank (scenarios/hydrostatic-90-3d.toml) at l0 = 0.0125, 0.01 and 0.008 m, a few
             steps, under /usr/bin/time -v: peak resident memory per particle at 0.01 m, and the
             slope over the three sizes (bytes per further particle).
Each run starts from the scene's initial state: the steps measured are the first ones of a tank at
rest with hydrostatic initial pressure (the PPE's warm start is good; a sloshing tank needs a few
more iterations). Writes DIR/speed-figures.json and DIR/speed-figures.md.

Usage: tools/speed_figures.py [--out DIR] [--slosh PATH] [--repeat N] [--steps N] [--pinned N] [--baseline PATH]
                              [--only per-step,growth,glass,terms,memory]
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


def run(args, scene, out, sets, threads, timed=False, cpu=None, binary=None):
    cmd = [binary or args.slosh, "run", os.path.join(ROOT, "scenarios", scene), "--out", out, "-q", "--threads", str(threads)]
    for s in sets:
        cmd += ["--set", s]
    if cpu is not None:
        cmd = ["taskset", "-c", str(cpu)] + cmd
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
    ap.add_argument("--only", default="per-step,growth,glass,terms,memory")
    ap.add_argument("--pinned", type=int, default=0, metavar="N",
                    help="per-step: also run one thread held on each of CPUs 0..N-1 (taskset)")
    ap.add_argument("--baseline", metavar="PATH",
                    help="per-step and glass: also run this slosh binary (the code before a change) in every "
                         "round (per-step at 1 and 2 threads), the two binaries' order alternating, and compare")
    args = ap.parse_args()
    os.environ.setdefault("OMP_WAIT_POLICY", "passive")
    os.makedirs(args.out, exist_ok=True)
    only = set(args.only.split(","))
    fig = {"steps": args.steps, "repeat": args.repeat}
    md = ["# Speed figures (tools/speed_figures.py)", ""]

    if "per-step" in only:
        us = {1: [], 2: []}
        base = {1: [], 2: []}
        base_solve = {1: [], 2: []}
        solve = {1: [], 2: []}
        pinned = {c: [] for c in range(args.pinned)}
        last = {}
        for r in range(args.repeat):
            # With --baseline the two binaries take turns going first: the host's speed drifts over
            # minutes, and a fixed order would hand one of them the slower half of every round.
            order = ["new", "base"] if r % 2 == 0 else ["base", "new"]
            for which in (order if args.baseline else ["new"]):
                binary, prefix, us_of, solve_of = ((None, "step", us, solve) if which == "new"
                                                   else (args.baseline, "step-base", base, base_solve))
                for t in (1, 2):
                    s = run(args, "hydrostatic-90-2d.toml", os.path.join(args.out, f"{prefix}-t{t}-{r}"), tank_sets(0.0025, args.steps), t,
                            binary=binary)
                    us_of[t].append(s["us_per_particle_step"])
                    solve_of[t].append(s["phase_seconds"]["ppe_solve"])
                    if which == "new":
                        last[t] = s
            # One thread held on each CPU in turn (taskset): on a shared or virtual machine the cores
            # do not run at one speed, and an unpinned one-thread run lands on either.
            for c in pinned:
                s = run(args, "hydrostatic-90-2d.toml", os.path.join(args.out, f"step-t1-cpu{c}-{r}"), tank_sets(0.0025, args.steps), 1, cpu=c)
                pinned[c].append(s["us_per_particle_step"])
        med = {t: statistics.median(v) for t, v in us.items()}
        # Each round's own 1-thread / 2-thread ratio (the two runs a minute apart), and their median:
        # less exposed to the host's drift than the ratio of the two medians.
        round_ratios = [a / b for a, b in zip(us[1], us[2])]
        fig["per_step"] = {"particles": last[2]["particles"], "steps": last[2]["steps"], "us_1_thread": us[1], "us_2_threads": us[2],
                           "median_us_1_thread": med[1], "median_us_2_threads": med[2], "speedup": med[1] / med[2],
                           "round_speedups": round_ratios, "median_round_speedup": statistics.median(round_ratios),
                           "fastest_us_1_thread": min(us[1]), "fastest_us_2_threads": min(us[2]),
                           "fastest_speedup": min(us[1]) / min(us[2]),
                           "ppe_iterations_mean": last[2]["ppe_iterations_mean"], "split_2_threads": split(last[2])}
        md += ["## 2D tank, l0 = 2.5 mm", "",
               f"{last[2]['particles']} particles, {last[2]['steps']} steps, {args.repeat} runs per thread count.", "",
               "| threads | us/particle-step (median) | runs |", "|---|---|---|",
               f"| 1 | {med[1]:.3f} | {', '.join(f'{x:.3f}' for x in us[1])} |",
               f"| 2 | {med[2]:.3f} | {', '.join(f'{x:.3f}' for x in us[2])} |", "",
               f"Two threads against one: {med[1] / med[2]:.2f}x (ratio of the medians); each round's own ratio: "
               f"{', '.join(f'{x:.2f}' for x in round_ratios)}, median {statistics.median(round_ratios):.2f}x; "
               f"the fastest runs' ratio {min(us[1]) / min(us[2]):.2f}x ({min(us[1]):.3f} against {min(us[2]):.3f} us). "
               f"PPE iterations (mean): {last[2]['ppe_iterations_mean']:.1f}.", "",
               # Load from other processes only ever slows a run, and it slows the 2-thread runs most
               # (they need both cores at every barrier), so the fastest run of each count is the
               # least disturbed one: the medians give the host as it was, the minima the code.
               "The fastest run of each thread count is the one the host disturbed least; the medians are the host as it was.", ""]
        if args.baseline:
            bmed = {t: statistics.median(v) for t, v in base.items()}
            fig["per_step"]["baseline"] = {"binary": args.baseline, "us_1_thread": base[1], "us_2_threads": base[2],
                                           "median_us_1_thread": bmed[1], "median_us_2_threads": bmed[2], "speedup": bmed[1] / bmed[2],
                                           "ppe_solve_s": base_solve, "ppe_solve_s_new": solve}
            md += [f"Against the baseline `{args.baseline}`, the same rounds, the binaries' order alternating:", "",
                   "| threads | baseline us/particle-step (median) | this binary | this / baseline | PPE solve (s): baseline, this | baseline runs |",
                   "|---|---|---|---|---|---|"]
            md += [f"| {t} | {bmed[t]:.3f} | {med[t]:.3f} | {med[t] / bmed[t]:.3f} | {statistics.median(base_solve[t]):.3f}, "
                   f"{statistics.median(solve[t]):.3f} | {', '.join(f'{x:.3f}' for x in base[t])} |" for t in (1, 2)]
            md += ["", f"Baseline two threads against one: {bmed[1] / bmed[2]:.2f}x.", ""]
        if pinned:
            fig["per_step"]["pinned_1_thread"] = {str(c): v for c, v in pinned.items()}
            md += ["| one thread held on | us/particle-step (median) | two threads against it | runs |", "|---|---|---|---|"]
            md += [f"| cpu {c} | {statistics.median(v):.3f} | {statistics.median(v) / med[2]:.2f}x | {', '.join(f'{x:.3f}' for x in v)} |"
                   for c, v in pinned.items()]
            md += [""]
        md += [
               "Split (2 threads): " + ", ".join(f"{k} {100 * v:.1f} %" for k, v in sorted(split(last[2]).items(), key=lambda kv: -kv[1])), ""]

    if "growth" in only:
        # --repeat runs per size, the sizes alternating, the median taken: single runs on shared
        # cores spread by up to 25 %.
        sizes = (0.005, 0.0025, 0.00125)
        runs = {l0: [] for l0 in sizes}
        for r in range(args.repeat):
            for l0 in sizes:
                runs[l0].append(run(args, "hydrostatic-90-2d.toml", os.path.join(args.out, f"growth-{l0}-{r}"), tank_sets(l0, args.steps), 2))
        rows = []
        for l0 in sizes:
            s = runs[l0][-1]
            rows.append({"l0": l0, "particles": s["particles"], "steps": s["steps"],
                         "us": statistics.median(x["us_per_particle_step"] for x in runs[l0]),
                         "us_runs": [x["us_per_particle_step"] for x in runs[l0]],
                         "ppe_iterations_mean": statistics.median(x["ppe_iterations_mean"] for x in runs[l0]), "split": split(s)})
        fig["growth"] = {"rows": rows, "us_growth": rows[-1]["us"] / rows[0]["us"],
                         "ppe_iteration_growth": rows[-1]["ppe_iterations_mean"] / rows[0]["ppe_iterations_mean"]}
        md += ["## Cost growth, 2 threads", "", f"Median of {args.repeat} runs per size.", "",
               "| l0 (m) | particles | steps | us/particle-step | runs | PPE iterations | PPE share |", "|---|---|---|---|---|---|---|"]
        for r in rows:
            ppe = r["split"].get("ppe_solve", 0) + r["split"].get("ppe_setup", 0) + r["split"].get("ppe_assembly", 0)
            md.append(f"| {r['l0']} | {r['particles']} | {r['steps']} | {r['us']:.3f} | {', '.join(f'{x:.3f}' for x in r['us_runs'])} | "
                      f"{r['ppe_iterations_mean']:.1f} | {100 * ppe:.1f} % |")
        md += ["", f"From {rows[0]['particles']} to {rows[-1]['particles']} particles: us/particle-step x{fig['growth']['us_growth']:.2f}, "
               f"PPE iterations x{fig['growth']['ppe_iteration_growth']:.2f}.", ""]

    if "glass" in only:
        # The default (facets reused while a particle moves < 0.1 l0 relative to the glass) and
        # every particle queried exactly, alternating.
        # With --baseline, the other binary's default run joins each round (the two taking turns
        # to go first), so that both wall shares see the same host.
        runs = {"reuse": [], "exact": [], "base": []}
        for r in range(args.repeat):
            variants = [("reuse", None, None), ("exact", "0", None)]
            if args.baseline:
                variants = ([("base", None, args.baseline)] + variants) if r % 2 else (variants + [("base", None, args.baseline)])
            for name, reuse, binary in variants:
                sets = ["simulation.end_time=0.1"] + ([f"model.wall_reuse_distance={reuse}"] if reuse else [])
                runs[name].append(run(args, "wine-glass.toml", os.path.join(args.out, f"glass-{name}-{r}"), sets, 2, binary=binary))
        def share(s):
            sp = split(s)
            return sum(sp.get(k, 0) for k in WALL_PHASES), sp
        med = {k: statistics.median(share(s)[0] for s in v) for k, v in runs.items() if v}
        s = runs["reuse"][-1]
        sp = share(s)[1]
        fig["glass"] = {"particles": s["particles"], "steps": s["steps"], "us": statistics.median(x["us_per_particle_step"] for x in runs["reuse"]),
                        "wall_share": med["reuse"], "wall_share_exact": med["exact"],
                        "wall_shares": [share(x)[0] for x in runs["reuse"]], "wall_shares_exact": [share(x)[0] for x in runs["exact"]],
                        "split": sp, "wall_queries": s["wall_queries"], "wall_queries_reused": s.get("wall_queries_reused", 0),
                        "wall_queries_skipped": s["wall_queries_skipped"]}
        md += ["## Wine glass, default l0, first 0.1 s, 2 threads", "",
               f"{s['particles']} particles, {s['steps']} steps, {fig['glass']['us']:.2f} us/particle-step (median of {args.repeat}); "
               f"wall pass (last run: queries {100 * sp.get('wall_queries', 0):.1f} %, terms {100 * sp.get('wall_terms', 0):.1f} %, guard "
               f"{100 * sp.get('guard', 0):.1f} %): **{100 * med['reuse']:.1f} %** of the step (median; runs "
               f"{', '.join(f'{100 * x:.1f}' for x in fig['glass']['wall_shares'])} %). Every particle queried exactly "
               f"(model.wall_reuse_distance = 0): {100 * med['exact']:.1f} %. {s['wall_queries']} queries, "
               f"{s.get('wall_queries_reused', 0)} reuses, {s['wall_queries_skipped']} skipped by the far-particle bound.", ""]
        if args.baseline:
            b_us = statistics.median(x["us_per_particle_step"] for x in runs["base"])
            fig["glass"]["baseline"] = {"binary": args.baseline, "us": b_us, "wall_share": med["base"],
                                        "wall_shares": [share(x)[0] for x in runs["base"]]}
            md += [f"Against the baseline `{args.baseline}`, the same rounds: {b_us:.2f} us/particle-step, wall pass "
                   f"**{100 * med['base']:.1f} %** (runs {', '.join(f'{100 * share(x)[0]:.1f}' for x in runs['base'])} %).", ""]

    if "terms" in only:
        variants = [("all on", []), ("viscosity off", ["model.viscosity=false"]),
                    ("artificial viscosity off", ["model.artificial_viscosity=false"]), ("collision off", ["model.collision=false"]),
                    ("all three off", ["model.viscosity=false", "model.artificial_viscosity=false", "model.collision=false"])]
        # The phases that hold the optional terms: the explicit stage (viscosity, and the wall's
        # virtual points it needs), collision, and the correction (pressure gradient plus the
        # artificial viscosity's).
        phases = ("explicit", "wall_terms", "collision", "correction")
        us = {name: [] for name, _ in variants}
        sec = {name: {ph: [] for ph in phases} for name, _ in variants}
        for r in range(args.repeat):
            for k, (name, sets) in enumerate(variants):
                s = run(args, "hydrostatic-90-2d.toml", os.path.join(args.out, f"terms-{k}-{r}"), tank_sets(0.0025, args.steps) + sets, 2)
                us[name].append(s["us_per_particle_step"])
                for ph in phases:
                    sec[name][ph].append(s["phase_seconds"].get(ph, 0.0))
        med = {k: statistics.median(v) for k, v in us.items()}
        med_sec = {k: {ph: statistics.median(v) for ph, v in d.items()} for k, d in sec.items()}
        fig["terms"] = {"us": us, "median_us": med, "ratio_to_all_on": {k: v / med["all on"] for k, v in med.items()},
                        "phase_seconds_median": med_sec}
        md += ["## Physics terms switched off, 2D tank l0 = 2.5 mm, 2 threads", "",
               "| variant | us/particle-step (median) | against all on | " + " | ".join(f"{ph} (s)" for ph in phases) + " | runs |",
               "|---|---|---|" + "---|" * len(phases) + "---|"]
        for name, _ in variants:
            md.append(f"| {name} | {med[name]:.3f} | {med[name] / med['all on']:.3f} | "
                      + " | ".join(f"{med_sec[name][ph]:.2f}" for ph in phases) + f" | {', '.join(f'{x:.3f}' for x in us[name])} |")
        md.append("")

    if "memory" in only:
        # The whole process at one size, and the cost of each further particle: the slope of peak
        # resident memory over three sizes (the program and its libraries, about 18 MB resident
        # before a scene is read since OSMesa is opened only to render, are in the first figure
        # and not in the slope).
        sizes = {}
        for l0 in (0.0125, 0.01, 0.008):
            s = run(args, "hydrostatic-90-3d.toml", os.path.join(args.out, f"memory-3d-{l0}"), [f"simulation.l0={l0}", "simulation.end_time=0.005"], 2, timed=True)
            sizes[l0] = (s["particles"], s["max_rss_kb"] * 1024)
        n, rss = sizes[0.01]
        per = rss / n
        (n0, r0), (n1, r1) = sizes[0.0125], sizes[0.008]
        marginal = (r1 - r0) / (n1 - n0)
        fig["memory"] = {"particles": n, "max_rss_kb": rss / 1024, "bytes_per_particle": per,
                         "sizes": {str(k): {"particles": v[0], "max_rss_bytes": v[1]} for k, v in sizes.items()},
                         "marginal_bytes_per_particle": marginal}
        md += ["## Peak memory, 3D tank", "",
               "| l0 (m) | particles | peak resident (MiB) | bytes per particle |", "|---|---|---|---|"]
        md += [f"| {k} | {v[0]} | {v[1] / 2**20:.1f} | {v[1] / v[0]:.0f} |" for k, v in sizes.items()]
        md += ["", f"At l0 = 0.01 m: **{per:.0f} bytes per particle** (the whole process: program, libraries and buffers). "
               f"Each further particle ({n0} -> {n1}): **{marginal:.0f} bytes**.", ""]

    with open(os.path.join(args.out, "speed-figures.json"), "w") as f:
        json.dump(fig, f, indent=2)
    with open(os.path.join(args.out, "speed-figures.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    print("\n".join(md))


if __name__ == "__main__":
    main()
