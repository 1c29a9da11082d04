#!/usr/bin/env python3
"""Writes the wine glass of the sloshing case as a watertight, outward-oriented binary STL of
exactly 18,432 triangles, in millimetres (as a CAD export would be; scenes read it with
scale = 0.001).

The paper's glass is a commercial one whose model drops the handle, filled to 25 % of its height
with about 57 mL. Ours is stemless (a handled glass without its handle): 110 mm tall, a 3 mm base,
3 mm walls, a bowl of inner radius 18 mm flat at the bottom, an 8 mm fillet, bulging to 36 mm at
50 mm and closing to 32 mm at the rim, with a rounded lip. Filled to 27.5 mm (25 %), it holds
about 57 mL (check with: slosh check-mesh assets/wine-glass.stl --scale 0.001 --fill-ratio 0.25).

The profile runs from the axis under the base, up the outside, over the lip and down the inside
back to the axis; revolved in 96 segments. With 98 profile points the two axis ends give 96
triangles each and the 95 bands between 192 each: 2 x 96 x 96 = 18,432.
Usage: tools/make_wine_glass.py [OUT.stl]   (default assets/wine-glass.stl)"""
import math
import os
import struct
import sys

SEGMENTS = 96
PROFILE_POINTS = 98
HEIGHT, BASE, WALL = 110.0, 3.0, 3.0  # mm
FLAT, FILLET = 18.0, 8.0              # mm: flat inner bottom radius, fillet radius
BULGE_Z, BULGE_R, RIM_R = 50.0, 36.0, 32.0


def inner_radius(z):
    z0 = BASE + FILLET
    r0 = FLAT + FILLET
    if z <= BULGE_Z:
        return r0 + (BULGE_R - r0) * math.sin(0.5 * math.pi * (z - z0) / (BULGE_Z - z0))
    return BULGE_R - (BULGE_R - RIM_R) * ((z - BULGE_Z) / (HEIGHT - BULGE_Z)) ** 2


def dense_profile():
    pts = [(0.0, 0.0)]  # axis, under the base
    pts += [(FLAT * k / 40, 0.0) for k in range(1, 41)]
    c = (FLAT, BASE + FILLET)  # outer fillet: centre shared with the inner one, radius + wall
    ro = FILLET + BASE
    pts += [(c[0] + ro * math.cos(a), c[1] + ro * math.sin(a)) for a in
            (-0.5 * math.pi + 0.5 * math.pi * k / 40 for k in range(1, 41))]
    zs = [BASE + FILLET + (HEIGHT - BASE - FILLET) * k / 400 for k in range(1, 401)]
    pts += [(inner_radius(z) + WALL, z) for z in zs]
    rim = inner_radius(HEIGHT)
    pts += [(rim + WALL / 2 + WALL / 2 * math.cos(a), HEIGHT + WALL / 2 * math.sin(a)) for a in
            (math.pi * k / 40 for k in range(1, 40))]
    pts += [(inner_radius(z), z) for z in reversed(zs)]
    pts += [(c[0] + FILLET * math.cos(a), c[1] + FILLET * math.sin(a)) for a in
            (-0.5 * math.pi * k / 40 for k in range(1, 41))]
    pts += [(FLAT * (1 - k / 40), BASE) for k in range(1, 41)]
    return pts


def resample(pts, n):
    acc = [0.0]
    for a, b in zip(pts, pts[1:]):
        acc.append(acc[-1] + math.dist(a, b))
    out, j = [], 0
    for k in range(n):
        s = acc[-1] * k / (n - 1)
        while j < len(acc) - 2 and acc[j + 1] < s:
            j += 1
        t = (s - acc[j]) / max(acc[j + 1] - acc[j], 1e-12)
        out.append((pts[j][0] + t * (pts[j + 1][0] - pts[j][0]), pts[j][1] + t * (pts[j + 1][1] - pts[j][1])))
    out[0], out[-1] = (0.0, 0.0), (0.0, BASE)
    return out


def main(path):
    prof = resample(dense_profile(), PROFILE_POINTS)
    ring = lambda r, z: [(r * math.cos(2 * math.pi * s / SEGMENTS), r * math.sin(2 * math.pi * s / SEGMENTS), z) for s in range(SEGMENTS)]
    rings = [ring(r, z) for r, z in prof[1:-1]]
    bottom, top = (0.0, 0.0, prof[0][1]), (0.0, 0.0, prof[-1][1])
    tris = []
    for s in range(SEGMENTS):
        s1 = (s + 1) % SEGMENTS
        tris.append((bottom, rings[0][s1], rings[0][s]))  # under the base: faces down
        for k in range(len(rings) - 1):
            a, b, c, d = rings[k][s], rings[k][s1], rings[k + 1][s1], rings[k + 1][s]
            tris += [(a, b, c), (a, c, d)]
        tris.append((top, rings[-1][s], rings[-1][s1]))  # inner bottom: faces up, into the bowl
    assert len(tris) == 18432, len(tris)
    with open(path, "wb") as f:
        f.write(b"slosh wine glass, millimetres".ljust(80, b" "))
        f.write(struct.pack("<I", len(tris)))
        for a, b, c in tris:
            u = [b[i] - a[i] for i in range(3)]
            v = [c[i] - a[i] for i in range(3)]
            n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
            ln = math.sqrt(sum(x * x for x in n)) or 1.0
            f.write(struct.pack("<12fH", *(x / ln for x in n), *a, *b, *c, 0))
    print(f"{path}: {len(tris)} triangles")


if __name__ == "__main__":
    import argparse
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out", nargs="?", metavar="OUT.stl", default=os.path.join(root, "assets", "wine-glass.stl"),
                    help="where to write the STL (default: assets/wine-glass.stl)")
    main(ap.parse_args().out)
