#!/usr/bin/python3
"""Plots every probe of RUN/probes.csv against time into RUN/<probe>.png: one figure per probe,
with a force probe's components (NAME.fx, ...) and a moving wall's motion (WALL.x, ...) together.
Units follow the column: Pa for pressure probes, m for wave gauges and displacements, N (N/m in 2D)
and N m for loads, degrees for angles. Usage: tools/plot_probes.py RUN"""
import argparse
import csv
import json
import os
import sys
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(run):
    if not os.path.isfile(os.path.join(run, "probes.csv")):
        print(f"plot_probes: {run} is not a run folder (no probes.csv); give the folder slosh run wrote", file=sys.stderr)
        return 2
    with open(os.path.join(run, "probes.csv")) as f:
        rows = list(csv.reader(f))
    header, data = rows[0], rows[1:]
    t = [float(r[0]) for r in data]
    groups = {}  # probe name -> its columns
    for c, name in enumerate(header[1:], start=1):
        groups.setdefault(name.split(".")[0], []).append((c, name))
    # The run folder's scene.toml is the scene as run (TOML): which probes are wave gauges.
    with open(os.path.join(run, "scene.toml"), "rb") as f:
        probes = tomllib.load(f).get("probes", [])
    gauges = {p.get("name") for p in probes if p.get("kind") == "wave_gauge"}
    for probe, cols in groups.items():
        fig, ax = plt.subplots(figsize=(7, 4))
        for c, name in cols:
            if name.endswith("_deg") and len(cols) > 1:
                continue  # angles get their own scale below
            ax.plot(t, [float(r[c]) for r in data], lw=1, label=name)
        if len(cols) == 1:
            gauge = probe in gauges
            ax.set_ylabel("elevation from the gauge's start (m)" if gauge else "pressure (Pa)")
        elif any(n.endswith(".fx") for _, n in cols):
            ax.set_ylabel("force (N, N/m in 2D) and moment (N m, N in 2D)")
        else:
            ax.set_ylabel("displacement (m)")
            angles = [(c, n) for c, n in cols if n.endswith("_deg")]
            if angles:
                ax2 = ax.twinx()
                for c, n in angles:
                    ax2.plot(t, [float(r[c]) for r in data], "--", lw=1, label=n)
                ax2.set_ylabel("angle (deg)")
                ax2.legend(loc="lower right")
        ax.set_xlabel("time (s)")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left")
        fig.tight_layout()
        fig.savefig(os.path.join(run, f"{probe}.png"), dpi=100)
        plt.close(fig)
    with open(os.path.join(run, "summary.json")) as f:
        s = json.load(f)
    print(f"{run}: {s['particles']} particles, {s['steps']} steps, {s['wall_time_s']:.1f} s, "
          f"{s['us_per_particle_step']:.2f} us/particle-step, lost {s['particles_lost']}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("Usage:")[0].strip())
    ap.add_argument("run", metavar="RUN", help="a run folder written by slosh run (holds probes.csv, scene.toml, summary.json)")
    sys.exit(main(ap.parse_args().run))
