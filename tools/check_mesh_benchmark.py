#!/usr/bin/env python3
"""Times `slosh check-mesh` on the 18,432-triangle wine glass and on a generated UV sphere of
exactly 1,000,000 triangles (written to a temporary folder, not kept), median of 3 runs each,
with the check's own timing (load excluded) and the whole command's.
Usage: tools/check_mesh_benchmark.py [--slosh PATH] [--out FILE.md]"""
import argparse
import json
import math
import os
import statistics
import struct
import subprocess
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def write_sphere(path, r=50.0, seg=1000, rings=501):
    pts = lambda i, j: (r * math.cos(math.pi * i / rings - math.pi / 2) * math.cos(2 * math.pi * j / seg),
                        r * math.cos(math.pi * i / rings - math.pi / 2) * math.sin(2 * math.pi * j / seg),
                        r * math.sin(math.pi * i / rings - math.pi / 2))
    tris = []
    for j in range(seg):
        tris.append(((0, 0, -r), pts(1, j + 1), pts(1, j)))
        tris.append(((0, 0, r), pts(rings - 1, j), pts(rings - 1, j + 1)))
    for i in range(1, rings - 1):
        for j in range(seg):
            a, b, c, d = pts(i, j), pts(i, j + 1), pts(i + 1, j + 1), pts(i + 1, j)
            tris += [(a, b, c), (a, c, d)]
    with open(path, "wb") as f:
        f.write(b"slosh benchmark sphere".ljust(80, b" "))
        f.write(struct.pack("<I", len(tris)))
        for t in tris:
            f.write(struct.pack("<12fH", 0, 0, 0, *t[0], *t[1], *t[2], 0))
    return len(tris)


def time_check(slosh, path, extra):
    walls, checks = [], []
    for _ in range(3):
        t0 = time.perf_counter()
        out = subprocess.run([slosh, "check-mesh", path, "--json"] + extra, capture_output=True, text=True)
        walls.append(time.perf_counter() - t0)
        checks.append(json.loads(out.stdout)["seconds"])
    return statistics.median(walls), statistics.median(checks), json.loads(out.stdout)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--slosh", default=os.path.join(ROOT, "build", "release", "slosh"))
    ap.add_argument("--out", default=os.path.join(ROOT, "runs", "check-mesh-benchmark.md"))
    a = ap.parse_args()
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    rows = []
    glass = os.path.join(ROOT, "assets", "wine-glass.stl")
    w, c, r = time_check(a.slosh, glass, ["--scale", "0.001", "--l0", "0.001", "--fill-ratio", "0.25"])
    rows.append(("wine glass", r["triangles"], w, c, r["verdict"]))
    with tempfile.TemporaryDirectory() as d:
        sphere = os.path.join(d, "sphere-1m.stl")
        n = write_sphere(sphere)
        w, c, r = time_check(a.slosh, sphere, ["--scale", "0.001", "--l0", "0.002"])
        rows.append(("UV sphere", n, w, c, r["verdict"]))
    with open(a.out, "w") as f:
        f.write("| mesh | triangles | command wall time (s, median of 3) | check time (s) | verdict |\n|---|---|---|---|---|\n")
        for name, n, w, c, v in rows:
            f.write(f"| {name} | {n:,} | {w:.3f} | {c:.3f} | {v} |\n")
    print(open(a.out).read())


if __name__ == "__main__":
    main()
