#!/usr/bin/env python3
"""Writes the fuzz seed corpus (tests/fuzz/corpus): tiny STL, OBJ, PLY and OFF files, ASCII and
binary, clean, open and non-manifold. The first byte of each seed picks the file name extension
(import_fuzz.cpp, kExtensions: 0 .stl, 1 .obj, 2 .ply, 3 .off). Run from anywhere:
    python3 tests/fuzz/make_seeds.py"""
import os
import struct

out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")
os.makedirs(out, exist_ok=True)
V = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0), (0, 0, 1), (1, 0, 1), (0, 1, 1), (1, 1, 1)]
F = [(0, 2, 3), (0, 3, 1), (4, 5, 7), (4, 7, 6), (0, 1, 5), (0, 5, 4), (2, 6, 7), (2, 7, 3), (0, 4, 6), (0, 6, 2), (1, 3, 7), (1, 7, 5)]
TV = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
T = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]


def write(name, selector, body):
    with open(os.path.join(out, name), "wb") as f:
        f.write(bytes([selector]) + body)


def obj(verts, faces):
    return ("".join("v %g %g %g\n" % v for v in verts) + "".join("f %d %d %d\n" % tuple(i + 1 for i in t) for t in faces)).encode()


stl = "solid t\n" + "".join("facet normal 0 0 0\nouter loop\n" + "".join("vertex %g %g %g\n" % TV[i] for i in t)
                            + "endloop\nendfacet\n" for t in T) + "endsolid t\n"
write("tetra-ascii.stl", 0, stl.encode())
binary = b"\0" * 80 + struct.pack("<I", len(F))
for t in F:
    binary += struct.pack("<3f", 0, 0, 0) + b"".join(struct.pack("<3f", *V[i]) for i in t) + b"\0\0"
write("box-binary.stl", 0, binary)
write("open-box.obj", 1, obj(V, F[2:]))
write("box-quads.obj", 1, ("".join("v %g %g %g\n" % v for v in V)
                           + "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n").encode())
header = ("ply\nformat %s 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
          "element face 4\nproperty list uchar int vertex_indices\nend_header\n")
write("tetra-ascii.ply", 2, ((header % "ascii") + "".join("%g %g %g\n" % v for v in TV)
                             + "".join("3 %d %d %d\n" % t for t in T)).encode())
write("tetra-binary.ply", 2, (header % "binary_little_endian").encode() + b"".join(struct.pack("<3f", *v) for v in TV)
      + b"".join(struct.pack("<B3i", 3, *t) for t in T))
write("tetra.off", 3, ("OFF\n4 4 6\n" + "".join("%g %g %g\n" % v for v in TV) + "".join("3 %d %d %d\n" % t for t in T)).encode())
# Two boxes sharing an edge: two parts and a non-manifold edge.
write("two-boxes.obj", 1, obj(V + [(x + 1, y + 1, z) for x, y, z in V], F + [tuple(i + 8 for i in t) for t in F]))
