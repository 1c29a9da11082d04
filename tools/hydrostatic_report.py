#!/usr/bin/python3
"""Hydrostatic validation report (issue: the backbone's figures).

Runs the 90-degree hydrostatic tank in 2D at l0 = 0.01 and 0.005 m and in 3D at l0 = 0.02 m,
and compares the bottom-centre probe with rho g h (h = 0.4 m, the nominal water depth):
  - error_final: relative error of the probe averaged over t in [4.5, 5] s;
  - error_max:   largest relative error of the probe over t in [1, 5] s ([0.5, 1] s with --quick);
with the wall time, microseconds per particle-step, particles lost and the phase split.
Writes DIR/hydrostatic.csv, DIR/hydrostatic.md, DIR/hydrostatic.json and DIR/hydrostatic.png.

Usage: tools/hydrostatic_report.py [--out DIR] [--slosh PATH] [--quick] [--threads N]
Runs under Debian's /usr/bin/python3 (numpy, matplotlib).
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RHO, G, DEPTH = 1000.0, 9.81, 0.4  # kg/m^3, m/s^2, m
THEORY = RHO * G * DEPTH  # Pa at the floor


def read_probe(path, name="bottom_centre"):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    t = [float(r["time"]) for r in rows]
    p = [float(r[name]) for r in rows]
    return t, p


def settled_state(run_dir, dimension):
    """The last frames' bulk pressure gradient and surface level: whether the error left is the l0/2
    offset of the surface condition (P = 0 at the surface particles) or a fault in the bulk.
    Returns (dP/dz over rho g, least-squares over the middle of the tank; mean height of the surface
    particles away from the walls), averaged over the last 6 frames; None without h5py."""
    try:
        import h5py
        import numpy as np
    except ImportError:
        return None
    with h5py.File(os.path.join(run_dir, "frames.h5"), "r") as f:
        keys = sorted(f["frames"].keys())[-6:]
        slopes, levels = [], []
        for k in keys:
            g = f["frames"][k]
            x = g["position"][:]
            p = g["pressure"][:]
            surf = g["free_surface"][:].astype(bool)
            z = x[:, dimension - 1]
            lateral = (x[:, 0] > 0.1) & (x[:, 0] < 0.5)
            if dimension == 3:
                lateral &= (x[:, 1] > 0.1) & (x[:, 1] < 0.5)
            bulk = lateral & (z > 0.05) & (z < 0.3) & ~surf
            a = np.vstack([z[bulk], np.ones(bulk.sum())]).T
            slopes.append(-np.linalg.lstsq(a, p[bulk], rcond=None)[0][0] / (RHO * G))
            levels.append(float(np.mean(z[lateral & surf & (z > 0.2)])))
    return float(np.mean(slopes)), float(np.mean(levels))


def evaluate(run_dir, end_time):
    t, p = read_probe(os.path.join(run_dir, "probes.csv"))
    # A run ends at its first step past end_time, so its last rows may lie just beyond it: the
    # windows run to the last row. The largest error is taken after the first second (the start's
    # transient), or over the second half of a shorter run (--quick runs 1 s).
    final = [v for s, v in zip(t, p) if s >= end_time - 0.5]
    settle = min(1.0, 0.5 * end_time)
    window = [v for s, v in zip(t, p) if s >= settle]
    mean_final = sum(final) / len(final)
    err_final = abs(mean_final - THEORY) / THEORY
    err_max = max(abs(v - THEORY) / THEORY for v in window)
    return mean_final, err_final, err_max, t, p


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(ROOT, "runs", "hydrostatic-report"))
    ap.add_argument("--slosh", default=os.path.join(ROOT, "build", "release", "slosh"))
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--quick", action="store_true", help="1 s runs at coarse l0, for a smoke test")
    args = ap.parse_args()
    os.environ.setdefault("OMP_WAIT_POLICY", "passive")
    os.makedirs(args.out, exist_ok=True)
    end = 1.0 if args.quick else 5.0
    cases = [("hydrostatic-90-2d", 0.01), ("hydrostatic-90-2d", 0.005), ("hydrostatic-90-3d", 0.02)]
    if args.quick:
        cases = [("hydrostatic-90-2d", 0.02), ("hydrostatic-90-3d", 0.04)]
    rows, series = [], []
    for scene, l0 in cases:
        run_dir = os.path.join(args.out, f"{scene}-l0-{l0:g}")
        cmd = [args.slosh, "run", os.path.join(ROOT, "scenarios", scene + ".toml"), "--out", run_dir, "-q",
               "--set", f"simulation.l0={l0}", "--set", f"simulation.end_time={end}"]
        if args.threads:
            cmd += ["--threads", str(args.threads)]
        print("running:", " ".join(cmd), flush=True)
        t0 = time.time()
        rc = subprocess.call(cmd)
        with open(os.path.join(run_dir, "summary.json")) as f:
            s = json.load(f)
        mean_final, err_final, err_max, t, p = evaluate(run_dir, end)
        settled = settled_state(run_dir, s["dimension"])
        ph = s["phase_seconds"]
        step_total = sum(v for k, v in ph.items() if k != "output")
        split = {k: ph[k] / step_total for k in ph if k != "output"}
        rows.append({
            "scene": scene, "dimension": s["dimension"], "l0_m": l0, "particles": s["particles"], "steps": s["steps"],
            "wall_time_s": round(s["wall_time_s"], 2), "us_per_particle_step": round(s["us_per_particle_step"], 3),
            "threads": s["threads"], "p_final_pa": round(mean_final, 1), "theory_pa": THEORY,
            "error_final_pct": round(100 * err_final, 3), "error_max_1_5s_pct": round(100 * err_max, 3),
            "particles_lost": s["particles_lost"], "completed": s["completed"], "exit_status": rc,
            "ppe_iterations_mean": round(s["ppe_iterations_mean"], 1), "ppe_iterations_max": s["ppe_iterations_max"],
            "split_neighbours": round(split["neighbours"], 3), "split_ppe_assembly": round(split["ppe_assembly"], 3),
            "split_ppe_solve": round(split["ppe_solve"], 3),
            "split_wall_queries": round(split["wall_queries"], 3),
            "split_rest": round(1 - split["neighbours"] - split["ppe_assembly"] - split["ppe_solve"] - split["wall_queries"], 3),
            "bulk_gradient_over_rho_g": round(settled[0], 4) if settled else "",
            "surface_particles_m": round(settled[1], 4) if settled else "",
        })
        series.append((f"{scene} l0={l0:g} m", t, p))
        print(f"  {rows[-1]}  ({time.time() - t0:.0f} s)", flush=True)

    keys = list(rows[0].keys())
    with open(os.path.join(args.out, "hydrostatic.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    with open(os.path.join(args.out, "hydrostatic.json"), "w") as f:
        json.dump(rows, f, indent=1)
    show = ["scene", "l0_m", "particles", "steps", "wall_time_s", "us_per_particle_step", "threads", "p_final_pa",
            "error_final_pct", "error_max_1_5s_pct", "particles_lost", "ppe_iterations_mean",
            "split_neighbours", "split_ppe_assembly", "split_ppe_solve", "split_wall_queries", "split_rest",
            "bulk_gradient_over_rho_g", "surface_particles_m"]
    with open(os.path.join(args.out, "hydrostatic.md"), "w") as f:
        f.write(f"Bottom-centre pressure against rho g h = {THEORY:.0f} Pa (error_final: mean over t in "
                f"[{end - 0.5:g}, {end:g}] s; error_max: over t in [{min(1.0, 0.5 * end):g}, {end:g}] s). Phase split: fraction of step time. "
                "bulk_gradient_over_rho_g: least-squares dP/dz of the settled bulk over rho g (1 = hydrostatic); "
                "surface_particles_m: mean height of the surface particles (the discrete solution is rho g times it).\n\n")
        f.write("| " + " | ".join(show) + " |\n|" + "---|" * len(show) + "\n")
        for r in rows:
            f.write("| " + " | ".join(str(r[k]) for k in show) + " |\n")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(8, 4.5))
        for label, t, p in series:
            ax.plot(t, p, lw=1, label=label)
        ax.axhline(THEORY, color="k", ls="--", lw=1, label="rho g h")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("bottom-centre pressure (Pa)")
        ax.set_ylim(0.9 * THEORY, 1.1 * THEORY)
        ax.legend()
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(os.path.join(args.out, "hydrostatic.png"), dpi=110)
    except ImportError:
        print("matplotlib missing: no plot (tools/install-deps.sh installs python3-matplotlib)", file=sys.stderr)
    print(open(os.path.join(args.out, "hydrostatic.md")).read())
    return 0 if all(r["completed"] and r["particles_lost"] == 0 for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
