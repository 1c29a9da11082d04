#!/usr/bin/python3
"""How the particles of a run are packed, frame by frame (a diagnostic for docs/decisions.md,
"Known problems": the pairing of the square lattice under load).

For every frame of RUN/frames.h5 it prints, in units of l0 (from RUN/summary.json):
  - nn1, nn2: the median distance from a particle to its nearest and second-nearest neighbour
    (1.0 and 1.0 on the square seed; about 1.07 on a hexagonal packing of the same density);
  - paired: the share of particles that are their nearest neighbour's nearest neighbour (on the
    square seed every particle has four nearest neighbours at once, so the share there is arbitrary);
  - below: the share whose nearest neighbour is closer than --collision-distance (in l0; the
    collision model's default is 0.85), where the collision model acts on approaching pairs.
A median nn1 at the collision distance means the particles sit in pairs held apart by it.

Usage: tools/packing_report.py RUN [--collision-distance 0.85] [--every K]
Runs under Debian's /usr/bin/python3 (numpy, h5py).
"""
import argparse
import json
import os
import sys

import h5py
import numpy as np

CHUNK = 512  # rows of the distance matrix formed at once (memory: CHUNK x particles doubles)


def nearest_two(x):
    """Distances to, and index of, the nearest and second-nearest other particle (brute force)."""
    n = len(x)
    d1, d2, i1 = np.empty(n), np.empty(n), np.empty(n, dtype=np.int64)
    for a in range(0, n, CHUNK):
        b = min(n, a + CHUNK)
        d = ((x[a:b, None, :] - x[None, :, :]) ** 2).sum(axis=2)
        d[np.arange(b - a), np.arange(a, b)] = np.inf  # not itself
        two = np.argpartition(d, 1, axis=1)[:, :2]
        dd = np.take_along_axis(d, two, axis=1)
        order = np.argsort(dd, axis=1)
        two = np.take_along_axis(two, order, axis=1)
        dd = np.take_along_axis(dd, order, axis=1)
        d1[a:b], d2[a:b], i1[a:b] = np.sqrt(dd[:, 0]), np.sqrt(dd[:, 1]), two[:, 0]
    return d1, d2, i1


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("--collision-distance", type=float, default=0.85, help="in l0")
    ap.add_argument("--every", type=int, default=1, help="every K-th frame")
    args = ap.parse_args()
    try:
        with open(os.path.join(args.run, "summary.json")) as f:
            summary = json.load(f)
        l0, dim = float(summary["l0"]), int(summary["dimension"])
        frames = h5py.File(os.path.join(args.run, "frames.h5"), "r", locking=False)["frames"]
    except (OSError, KeyError, ValueError) as e:
        sys.exit(f"{args.run}: not a finished slosh run folder with summary.json and frames.h5 ({e})")
    print("time_s  nn1_l0  nn2_l0  paired  below_collision")
    for name in sorted(frames.keys())[:: max(1, args.every)]:
        g = frames[name]
        x = g["position"][:, :dim]
        if len(x) < 3:
            continue
        d1, d2, i1 = nearest_two(x)
        paired = np.mean(i1[i1] == np.arange(len(x)))
        below = np.mean(d1 < args.collision_distance * l0)
        print(f"{g.attrs['time']:6.3f}  {np.median(d1) / l0:6.3f}  {np.median(d2) / l0:6.3f}  {paired:6.2f}  {below:6.2f}")


if __name__ == "__main__":
    main()
