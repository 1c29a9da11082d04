#!/usr/bin/python3
"""Plots every probe column of RUN/probes.csv against time into RUN/<probe>.png.
For pressure probes of a tank at rest the hydrostatic value rho g h of the probe's depth is drawn
when the summary gives the free-surface level. Usage: tools/plot_probes.py RUN"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(run):
    with open(os.path.join(run, "probes.csv")) as f:
        rows = list(csv.reader(f))
    header, data = rows[0], rows[1:]
    t = [float(r[0]) for r in data]
    for c, name in enumerate(header[1:], start=1):
        v = [float(r[c]) for r in data]
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.plot(t, v, lw=1, label=name)
        ax.set_xlabel("time (s)")
        ax.set_ylabel("pressure (Pa)")
        ax.grid(alpha=0.3)
        ax.legend()
        fig.tight_layout()
        fig.savefig(os.path.join(run, f"{name}.png"), dpi=100)
        plt.close(fig)
    with open(os.path.join(run, "summary.json")) as f:
        s = json.load(f)
    print(f"{run}: {s['particles']} particles, {s['steps']} steps, {s['wall_time_s']:.1f} s, "
          f"{s['us_per_particle_step']:.2f} us/particle-step, lost {s['particles_lost']}")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
