#!/usr/bin/env python3
"""Writes a closed, outward-oriented box as a binary STL, each face split into an n x m grid of
quads (2 triangles each): the tanks of the over-refined and coarse mesh hard cases.
Usage: tools/make_box_mesh.py OUT.stl LX LY LZ NX NY NZ   (metres; subdivisions per axis)"""
import argparse
import struct
import sys


def main(out, lx, ly, lz, nx, ny, nz):
    size, cells = (lx, ly, lz), (nx, ny, nz)
    tris = []
    for axis in range(3):
        u, v = (axis + 1) % 3, (axis + 2) % 3
        for side in (0, 1):
            normal = [0.0, 0.0, 0.0]
            normal[axis] = 1.0 if side else -1.0
            for i in range(cells[u]):
                for j in range(cells[v]):
                    def p(a, b):
                        q = [0.0, 0.0, 0.0]
                        q[axis] = size[axis] * side
                        q[u] = size[u] * a / cells[u]
                        q[v] = size[v] * b / cells[v]
                        return q
                    a, b, c, d = p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)
                    quad = [(a, b, c), (a, c, d)] if side else [(a, c, b), (a, d, c)]
                    tris += [(normal, t) for t in quad]
    with open(out, "wb") as f:
        f.write(b"slosh box mesh".ljust(80, b" "))
        f.write(struct.pack("<I", len(tris)))
        for n, t in tris:
            f.write(struct.pack("<12fH", *n, *t[0], *t[1], *t[2], 0))
    print(f"{out}: {len(tris)} triangles")


def positive(kind):
    def parse(text):
        v = kind(text)
        if not v > 0:
            raise argparse.ArgumentTypeError(f"{text}: must be greater than 0")
        return v
    return parse


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("Usage:")[0].strip())
    ap.add_argument("out", metavar="OUT.stl")
    for name in ("lx", "ly", "lz"):
        ap.add_argument(name, type=positive(float), metavar=name.upper(), help="edge length (m)")
    for name in ("nx", "ny", "nz"):
        ap.add_argument(name, type=positive(int), metavar=name.upper(), help="subdivisions along the axis (1 or more)")
    a = ap.parse_args()
    sys.exit(main(a.out, a.lx, a.ly, a.lz, a.nx, a.ny, a.nz))
