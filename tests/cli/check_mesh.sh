#!/usr/bin/env bash
# slosh check-mesh at the command line: the exit status says usable (0), usable with warnings (1)
# or not usable (2); --json parses; --repair writes a mesh that checks clean; malformed files are
# a one-line error with status 2.
set -u
slosh=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0
python3 - "$work" <<'PY'
import sys, os
d = sys.argv[1]
V = [(0,0,0),(1,0,0),(0,1,0),(1,1,0),(0,0,1),(1,0,1),(0,1,1),(1,1,1)]
F = [(0,2,3),(0,3,1),(4,5,7),(4,7,6),(0,1,5),(0,5,4),(2,6,7),(2,7,3),(0,4,6),(0,6,2),(1,3,7),(1,7,5)]
def obj(name, verts, faces):
    with open(os.path.join(d, name), "w") as f:
        for v in verts: f.write("v %g %g %g\n" % v)
        for t in faces: f.write("f %d %d %d\n" % tuple(i + 1 for i in t))
obj("clean.obj", V, F)
obj("open.obj", V, F[2:])
obj("flipped.obj", V, F[:5] + [(0,4,5)] + F[6:])
obj("mm.obj", [(90*x, 90*y, 120*z) for x, y, z in V], F)
obj("inside-out.obj", V, [(a, c, b) for a, b, c in F])
open(os.path.join(d, "empty.stl"), "w").close()
with open(os.path.join(d, "truncated.stl"), "wb") as f:
    f.write(b"\0" * 80 + (1000).to_bytes(4, "little") + b"\0" * 60)
with open(os.path.join(d, "garbage.ply"), "wb") as f:
    f.write(b"\x01\x02 not a mesh \xff\xfe" * 10)
with open(os.path.join(d, "no-end-header.ply"), "w") as f:  # assimp 5.2 hangs on this unless we refuse it first
    f.write("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n0 0 0\n1 0 0\n0 1 0\n")
with open(os.path.join(d, "bad-index.off"), "w") as f:  # a face past the vertex list aborted assimp's triangulation
    f.write("OFF\n4 4 6\n0 0 0\n1 0 0 \n\n01 10 0 1\n3 0 2 9\n3 0 1 3\n3 0 3 2\n3 1 2 3\n")
with open(os.path.join(d, "junk-faces.ply"), "w") as f:  # wrong primitive flags aborted assimp's triangulation
    f.write("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 4\n"
            "property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 0\n3 0 2 1\n3 0 nt vertex 4\n"
            "property1 3\n3 0 3 2\n3 1 2 3\n")
with open(os.path.join(d, "empty-faces.ply"), "wb") as f:  # only empty faces: the same abort
    f.write(b"ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
            b"element face 4\nproperty list uchar int vertex_indices\nend_header\n" + b"\0" * 48 + b"\0" * 4)
with open(os.path.join(d, "huge-list.ply"), "w") as f:  # assimp reserved 7 GB for this face list count (tests/fuzz)
    f.write("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\n"
            "property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3333333333333333333 0 2 1\n")
with open(os.path.join(d, "huge-count.ply"), "w") as f:  # more rows than the file has bytes
    f.write("ply\nformat binary_little_endian 1.0\nelement vertex 900000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n")
with open(os.path.join(d, "lines.obj"), "w") as f:
    f.write("v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nl 2 3\n")
with open(os.path.join(d, "wrong-extension.ply"), "w") as f:  # an OBJ under a PLY name
    for v in V: f.write("v %g %g %g\n" % v)
    for t in F: f.write("f %d %d %d\n" % tuple(i + 1 for i in t))
PY
expect() {  # file, status, text
  local out rc
  out=$(timeout 60 "$slosh" check-mesh "$work/$1" --l0 0.05 2>&1); rc=$?
  if [ "$rc" -ne "$2" ] || ! grep -q -- "$3" <<<"$out"; then
    echo "FAIL $1: status $rc (want $2), output:"; echo "$out"; fail=1
  else echo "ok   $1: status $rc, '$3'"; fi
}
expect clean.obj 0 "verdict: usable"
expect open.obj 2 "not watertight: 4 boundary edges in 1 open loop"
expect open.obj 2 "enclosed volume: none (the surface is not closed)"
expect flipped.obj 1 "inconsistent orientation across 3 edges"
expect mm.obj 1 "scale 0.001"
expect inside-out.obj 1 "inside-out"
expect empty.stl 2 "empty"
expect truncated.stl 2 "header says 1000 triangles"
expect garbage.ply 2 "cannot be read"
expect lines.obj 2 "no triangles"
expect no-end-header.ply 2 "no end_header line"
expect bad-index.off 2 "cannot be read"
expect junk-faces.ply 2 "junk-faces.ply:16: PLY face list count"
expect huge-list.ply 2 "huge-list.ply:13: PLY face list count"
expect huge-count.ply 2 "more than a"
expect empty-faces.ply 2 "no triangles"
expect wrong-extension.ply 2 "cannot be read"
json=$("$slosh" check-mesh "$work/flipped.obj" --json --fill-ratio 0.5 --l0 0.05)
python3 -c 'import json,sys; r=json.loads(sys.argv[1]); assert r["inconsistent_edges"]==3 and r["exit_status"]==1, r' "$json" \
  && echo "ok   --json" || { echo "FAIL --json: $json"; fail=1; }
# An open surface encloses no volume: null in the JSON, as "none" in the text; a count is whole.
json=$("$slosh" check-mesh "$work/open.obj" --json --fill-ratio 0.5 --l0 0.05)
python3 -c 'import json,sys; r=json.loads(sys.argv[1]); assert r["signed_volume_m3"] is None and r["particles_estimate"] == int(r["particles_estimate"]), r' "$json" \
  && echo "ok   --json: an open mesh has no volume" || { echo "FAIL --json open mesh: $json"; fail=1; }
"$slosh" check-mesh "$work/inside-out.obj" --repair "$work/fixed.stl" > /dev/null 2>&1
expect fixed.stl 0 "enclosed volume 1 m^3 (normals outward)"
# The repair is written as binary STL: a name promising another format is refused.
msg=$("$slosh" check-mesh "$work/inside-out.obj" --repair "$work/fixed.obj" 2>&1); rc=$?
if [ "$rc" -eq 2 ] && grep -q "give it a .stl name" <<<"$msg" && [ ! -e "$work/fixed.obj" ]; then echo "ok   --repair x.obj refused"
else echo "FAIL --repair x.obj: exit $rc, $msg"; fail=1; fi
msg=$("$slosh" check-mesh "$work/inside-out.obj" --json --repair "$work/no-such-folder/fixed.stl" 2>&1); rc=$?
if [ "$rc" -eq 2 ] && grep -q "does not exist" <<<"$msg" && ! grep -q '"exit_status"' <<<"$msg"; then echo "ok   --repair into a missing folder refused before the report"
else echo "FAIL --repair into a missing folder: exit $rc, $msg"; fail=1; fi
# --preview: boundary edges are drawn in red (230, 25, 25), inconsistent ones in orange (255, 140, 0)
# (app/check_mesh.cpp, the README's colour key); a clean box has neither.
count_color() {  # png, r, g, b: how many pixels have exactly that colour
  /usr/bin/python3 -c 'import sys, numpy as np, matplotlib.image as im
a = np.rint(im.imread(sys.argv[1])[:, :, :3] * 255).astype(int)
print(int(np.all(a == [int(v) for v in sys.argv[2:5]], axis=2).sum()))' "$@"
}
for f in clean open flipped; do
  timeout 60 "$slosh" check-mesh "$work/$f.obj" --preview "$work/$f.png" > /dev/null 2>&1
  [ -s "$work/$f.png" ] || { echo "FAIL --preview wrote no $f.png"; fail=1; }
done
red_open=$(count_color "$work/open.png" 230 25 25); red_clean=$(count_color "$work/clean.png" 230 25 25)
orange_flipped=$(count_color "$work/flipped.png" 255 140 0); orange_clean=$(count_color "$work/clean.png" 255 140 0)
if [ "$red_open" -gt 500 ] && [ "$red_clean" -eq 0 ] && [ "$orange_flipped" -gt 300 ] && [ "$orange_clean" -eq 0 ]; then
  echo "ok   --preview: red $red_open px on the open box, orange $orange_flipped px on the flipped one, none on the clean box"
else
  echo "FAIL --preview: red open $red_open, red clean $red_clean, orange flipped $orange_flipped, orange clean $orange_clean"; fail=1
fi
out=$(timeout 60 "$slosh" check-mesh "$work/clean.obj" --preview "$work/no-such-folder/x.png" 2>&1); rc=$?
if [ "$rc" -eq 2 ] && grep -q "folder .* does not exist" <<<"$out" && [ ! -e "$work/no-such-folder" ]; then echo "ok   --preview to a missing folder: status 2"
else echo "FAIL --preview to a missing folder: status $rc, $out"; fail=1; fi
out=$(timeout 60 "$slosh" check-mesh "$work/clean.obj" --preview "$work" 2>&1); rc=$?
if [ "$rc" -eq 2 ] && grep -q "is a folder" <<<"$out"; then echo "ok   --preview onto a folder: status 2"
else echo "FAIL --preview onto a folder: status $rc, $out"; fail=1; fi
exit $fail
