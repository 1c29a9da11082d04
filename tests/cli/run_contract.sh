#!/usr/bin/env bash
# The run folder contract (README "Run folder"): files, HDF5 layout, CSV header, summary keys.
set -eu
slosh=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
root=$(cd "$(dirname "$0")/../.." && pwd)
"$slosh" run "$root/scenarios/hydrostatic-90-2d.toml" --out "$work/run" -q \
  --set simulation.l0=0.04 --set simulation.end_time=0.05 --set output.frame_interval=0.02
for f in frames.h5 frames.xdmf probes.csv summary.json scene.toml; do
  [ -s "$work/run/$f" ] || { echo "FAIL: $f missing"; exit 1; }
done
head -1 "$work/run/probes.csv" | grep -qx 'time,bottom_centre' || { echo "FAIL: probes.csv header"; exit 1; }
for key in slosh_version particles steps wall_time_s us_per_particle_step particles_lost ppe_iterations_mean ppe_iterations_max completed; do
  grep -q "\"$key\"" "$work/run/summary.json" || { echo "FAIL: summary.json lacks $key"; exit 1; }
done
grep -q '"completed": true' "$work/run/summary.json" || { echo "FAIL: run did not complete"; exit 1; }
grep -q '"particles_lost": 0' "$work/run/summary.json" || { echo "FAIL: particles lost"; exit 1; }
grep -q 'frames.h5:/frames/000000/position' "$work/run/frames.xdmf" || { echo "FAIL: xdmf index"; exit 1; }
# A full disk (a file-size limit stands in for it): the run stops at the first frame it cannot
# write, with one line and exit 3, says so in summary.json, and frames.xdmf lists the complete
# frames only (it crashed at exit, with completed: true and thousands of HDF5 lines, before).
set +e
( trap '' XFSZ; ulimit -f 120; "$slosh" run "$root/scenarios/hydrostatic-90-2d.toml" --out "$work/full" -q \
    --set simulation.l0=0.02 --set simulation.end_time=0.5 --set output.frame_interval=0.05 2> "$work/full.err" ); rc=$?
set -e
[ "$rc" -eq 3 ] && [ "$(wc -l < "$work/full.err")" -eq 1 ] && grep -q "is the disk full" "$work/full.err" \
  || { echo "FAIL: a full disk gave exit $rc: $(head -3 "$work/full.err")"; exit 1; }
/usr/bin/python3 - "$work/full" <<'PY' || { echo "FAIL: the stopped run's summary or index is wrong"; exit 1; }
import json, sys, xml.etree.ElementTree as ET
s = json.load(open(sys.argv[1] + "/summary.json"))
assert s["completed"] is False and "frames.h5" in s["stop_reason"], s
import h5py
frames = len(ET.parse(sys.argv[1] + "/frames.xdmf").findall(".//Time"))
# Every complete frame is indexed, counted, and readable: frames.h5 opens (closing it after the
# failed write had left it refused as truncated) and holds exactly those frames.
with h5py.File(sys.argv[1] + "/frames.h5", "r") as f:
    stored = len(f["frames"])
    last = f["frames"][sorted(f["frames"])[-1]]["pressure"][:]
assert frames >= 1 and s["frames"] == frames == stored and len(last) > 0, (s["frames"], frames, stored)
print(f"ok   a full disk stops the run: exit 3, {frames} complete frames indexed")
PY
# A pressure solve cut short (2 iterations; at l0 = 0.02 m the dam break has more unknowns than
# the AMG's direct coarse level, which would solve it in one) is said, with the count of such steps, even with -q.
msg=$("$slosh" run "$root/scenarios/dambreak-2d.toml" --out "$work/short-solve" -q --set simulation.l0=0.02 \
  --set simulation.end_time=0.02 --set model.ppe_max_iterations=2 2>&1)
grep -q "the pressure solve did not reach its tolerance" <<<"$msg" || { echo "FAIL: an unconverged PPE went unreported: $msg"; exit 1; }
# A probe interval shorter than the stable step limits the step: every interval gets its row.
"$slosh" run "$root/scenarios/hydrostatic-90-2d.toml" --out "$work/fine-probes" -q --set simulation.l0=0.04 \
  --set simulation.end_time=0.01 --set output.probe_interval=0.001
/usr/bin/python3 -c 'import json, sys; s = json.load(open(sys.argv[1] + "/summary.json")); rows = len(open(sys.argv[1] + "/probes.csv").readlines()) - 1
assert s["dt_bound_steps"]["output"] == s["steps"] and rows == s["steps"] + 1, (s["dt_bound_steps"], s["steps"], rows)' "$work/fine-probes" \
  || { echo "FAIL: a probe interval below the step did not limit it"; exit 1; }
# The phases are parts of the stepping loop that wall_time_s measures: they cannot add up to more.
/usr/bin/python3 -c 'import json, sys; s = json.load(open(sys.argv[1])); t = sum(s["phase_seconds"].values())
assert t <= s["wall_time_s"], (t, s["wall_time_s"])' "$work/run/summary.json" || { echo "FAIL: phase_seconds sum past wall_time_s"; exit 1; }
if [ -x /usr/bin/python3 ] && /usr/bin/python3 -c 'import h5py' 2>/dev/null; then
  /usr/bin/python3 - "$work/run/frames.h5" <<'PY'
import sys, h5py
f = h5py.File(sys.argv[1], "r")
frames = sorted(f["frames"].keys())
assert len(frames) >= 3, frames
for k in frames:
    g = f["frames"][k]
    n = g["pressure"].shape[0]
    assert g["position"].shape == (n, 3) and g["velocity"].shape == (n, 3) and g["type"].shape == (n,)
    assert (g["position"][:, 2] == 0).all(), "2D runs write z = 0"
    assert "time" in g.attrs
    units = {name: g[name].attrs["units"] for name in ("position", "velocity", "pressure", "type", "free_surface")}
    units = {k: v.decode() if isinstance(v, bytes) else v for k, v in units.items()}
    assert units == {"position": "m", "velocity": "m/s", "pressure": "Pa", "type": "1", "free_surface": "1"}, units
print("ok   frames.h5:", len(frames), "frames of", n, "particles, with units")
PY
fi
# An end time between two frame times still ends on a frame: the end state.
"$slosh" run "$root/scenarios/hydrostatic-90-2d.toml" --out "$work/off-grid" -q \
  --set simulation.l0=0.04 --set simulation.end_time=0.05 --set output.frame_interval=0.03
if [ -x /usr/bin/python3 ] && /usr/bin/python3 -c 'import h5py' 2>/dev/null; then
  /usr/bin/python3 - "$work/off-grid/frames.h5" <<'PY' || { echo "FAIL: the last frame is not the end state"; exit 1; }
import sys, h5py
f = h5py.File(sys.argv[1], "r")
times = [f["frames"][k].attrs["time"] for k in sorted(f["frames"].keys())]
assert times[-1] >= 0.05 - 1e-9, times
print("ok   the last frame is the end state:", [round(t, 4) for t in times])
PY
fi
# The run folder's scene.toml is the scene as run: run again from it (elsewhere, so relative paths
# must have been made absolute), it repeats the run to the bit, --set values included.
"$slosh" run "$work/run/scene.toml" --out "$work/again" -q
cmp -s "$work/run/probes.csv" "$work/again/probes.csv" || { echo "FAIL: a run from RUN/scene.toml differs from the run"; exit 1; }
# A scene with a mesh file (a relative path in the scenario), at a coarse l0: the rewritten path
# must find the mesh from the run folder, and the run keeps the scene's name.
"$slosh" run "$root/scenarios/hard-mesh-coarse-3d.toml" --out "$work/mesh" -q --set simulation.l0=0.04 --set simulation.end_time=0.01
"$slosh" run "$work/mesh/scene.toml" --out "$work/mesh-again" -q
cmp -s "$work/mesh/probes.csv" "$work/mesh-again/probes.csv" || { echo "FAIL: a mesh scene run from RUN/scene.toml differs"; exit 1; }
grep -q '"scene": "hard-mesh-coarse-3d"' "$work/mesh-again/summary.json" || { echo "FAIL: the rerun lost the scene's name"; exit 1; }
# Running into the scene file's own folder would delete that run: refused.
set +e
"$slosh" run "$work/mesh/scene.toml" --out "$work/mesh" -q 2> /dev/null; rc=$?
set -e
[ "$rc" -eq 2 ] || { echo "FAIL: a run into its scene's folder gave exit $rc, not 2 (bad input)"; exit 1; }
[ -s "$work/mesh/probes.csv" ] || { echo "FAIL: the refused run deleted the run it was reading"; exit 1; }
echo "ok   RUN/scene.toml repeats the run"
# frames.xdmf shows the walls where they stood (ParaView reads nothing else): every frame is a
# collection of the particles and each wall; the tank of a surge run (3D, triangles) and of a roll
# run (2D, segments) moves, so their frames point to world-frame vertices that must be
# R x_body + t of that frame's pose, and a frame at rest points to the body-frame vertices.
/usr/bin/python3 -c 'import h5py, numpy' || { echo "FAIL: Debian's python3-h5py and python3-numpy are needed (tools/install-deps.sh)"; exit 1; }
for scene in sloshing-surge-3d sloshing-roll-2d; do
  "$slosh" run "$root/scenarios/$scene.toml" --out "$work/$scene" -q \
    --set simulation.l0=0.05 --set simulation.end_time=0.3 --set output.frame_interval=0.1
  /usr/bin/python3 - "$work/$scene" <<'PY' || { echo "FAIL: $scene: frames.xdmf does not place the walls"; exit 1; }
import sys, h5py, numpy as np, xml.etree.ElementTree as ET
run = sys.argv[1]
dimension = int(h5py.File(run + "/frames.h5", "r").attrs["dimension"])
h = h5py.File(run + "/frames.h5", "r")
walls = [h["walls"][w] for w in sorted(h["walls"].keys())]
frames = ET.parse(run + "/frames.xdmf").getroot().find("Domain/Grid").findall("Grid")
assert len(frames) == len(h["frames"]) >= 3, (len(frames), len(h["frames"]))
def data(item):
    path = item.text.strip()
    assert path.startswith("frames.h5:"), path
    d = h[path[len("frames.h5:"):]][:]
    assert list(d.shape) == [int(v) for v in item.get("Dimensions").split()], (path, d.shape, item.get("Dimensions"))
    return d
moved = 0
for k, frame in enumerate(frames):
    assert frame.get("CollectionType") == "Spatial" and frame.find("Time") is not None, frame.attrib
    grids = {g.get("Name"): g for g in frame.findall("Grid")}
    assert set(grids) == {"particles"} | {w.attrs["name"].decode() if isinstance(w.attrs["name"], bytes) else w.attrs["name"] for w in walls}, grids.keys()
    # The particles' vertex cells: without them ParaView's Xdmf3 readers draw nothing.
    n = h["frames"][f"{k:06d}"]["pressure"].shape[0]
    assert (data(grids["particles"].find("Topology/DataItem")) == np.arange(n)).all(), k
    pose = h["frames"][f"{k:06d}"]["wall_pose"][:]
    for w, wall in enumerate(walls):
        name = wall.attrs["name"]
        g = grids[name.decode() if isinstance(name, bytes) else name]
        faces = data(g.find("Topology/DataItem"))
        topology = g.find("Topology")
        assert (faces == wall["faces"][:]).all(), (k, w)
        assert (topology.get("TopologyType"), topology.get("NodesPerElement")) == (("Triangle", None) if dimension == 3 else ("Polyline", "2")), topology.attrib
        xyz = data(g.find("Geometry/DataItem"))
        R, t = pose[w, :9].reshape(3, 3), pose[w, 9:]
        want = wall["vertices"][:] @ R.T + t
        assert np.abs(xyz - want).max() < 1e-12, (k, w, np.abs(xyz - want).max())
        moved += not np.allclose(R @ [1, 1, 1] + t, [1, 1, 1], atol=0, rtol=0)
assert moved >= 2, "the surge tank never left its rest pose in the index"
print(f"ok   frames.xdmf ({dimension}D): {len(frames)} frames, each the particles and {len(walls)} wall(s) where they stood ({moved} moved)")
PY
done
# A pressure probe reads only the fluid it can see (engine/probes.hpp): one a spacing below the
# floor of a tank at rest would read NaN in every row (all the fluid in its reach lies behind the
# floor), so the run is refused with the probe's line; one l0/8 below the floor (a sensor given a
# little inside a CAD surface) runs and reads the floor's pressure.
cp "$root/scenarios/hydrostatic-90-2d.toml" "$work/buried.toml"
printf '[[probes]]\nname = "under_floor"\nkind = "pressure"\nposition = [0.3, -0.04]\n' >> "$work/buried.toml"
set +e
msg=$("$slosh" run "$work/buried.toml" --out "$work/buried" -q --set simulation.l0=0.04 --set simulation.end_time=0.02 2>&1); rc=$?
set -e
[ "$rc" -eq 2 ] && grep -q "buried.toml:[0-9]*: probe 'under_floor' at (0.3, -0.04) m lies inside a solid wall or outside the tank" <<<"$msg" \
  || { echo "FAIL: a probe buried below the floor was not refused (exit $rc): $msg"; exit 1; }
cp "$root/scenarios/hydrostatic-90-2d.toml" "$work/shallow.toml"
printf '[[probes]]\nname = "in_floor"\nkind = "pressure"\nposition = [0.3, -0.005]\n' >> "$work/shallow.toml"
"$slosh" run "$work/shallow.toml" --out "$work/shallow" -q --set simulation.l0=0.04 --set simulation.end_time=0.02
# It reads the pressure of its own depth: the floor probe's, plus rho g (l0 / 8) = 49 Pa (measured:
# 49-53 Pa). The bracket [0, 2 rho g l0 / 8] holds it to the floor's value at least and to no more
# than twice the extra depth; the rows must cover the run (an empty file compares nothing).
/usr/bin/python3 -c 'import csv, sys; rows = list(csv.DictReader(open(sys.argv[1])))
depth_term = 1000.0 * 9.81 * 0.04 / 8
assert len(rows) >= 3, len(rows)
assert all(0.0 <= float(r["in_floor"]) - float(r["bottom_centre"]) <= 2.0 * depth_term for r in rows), rows[:3]' \
  "$work/shallow/probes.csv" || { echo "FAIL: a probe l0/8 inside the floor did not read the floor pressure"; exit 1; }
echo "ok   a probe a spacing below the floor is refused; one l0/8 inside it reads the floor"
# A run stopped by a signal (Ctrl-C) ends with every frame it wrote in frames.xdmf: the index's
# rewrites are spaced out while frames come fast (output/frame_writer.hpp), and the writer's
# finish lists the rest. 200 particles and a frame a millisecond: thousands of frames a minute.
"$slosh" run "$root/scenarios/sloshing-surge-2d.toml" --out "$work/stopped" -q --set simulation.l0=0.02 \
  --set simulation.end_time=60 --set output.frame_interval=0.001 2> "$work/stopped.err" &
pid=$!
# Until some hundreds of frames are out (at most 60 s). frames.xdmf appears after the run's signal
# handler is in place, so the signal is sent only once it exists.
for _ in $(seq 600); do
  [ -s "$work/stopped/frames.xdmf" ] && [ "$(grep -c '<Time ' "$work/stopped/frames.xdmf")" -ge 300 ] && break
  sleep 0.1
done
[ -s "$work/stopped/frames.xdmf" ] || { kill "$pid"; echo "FAIL: no frames.xdmf after 60 s"; exit 1; }
kill -INT "$pid"
set +e
wait "$pid"; rc=$?
set -e
[ "$rc" -eq 3 ] || { echo "FAIL: a run stopped by SIGINT gave exit $rc: $(head -3 "$work/stopped.err")"; exit 1; }
/usr/bin/python3 - "$work/stopped" <<'PY' || { echo "FAIL: the stopped run's index does not list its frames"; exit 1; }
import h5py, json, sys, xml.etree.ElementTree as ET
s = json.load(open(sys.argv[1] + "/summary.json"))
times = [float(t.get("Value")) for t in ET.parse(sys.argv[1] + "/frames.xdmf").findall(".//Time")]
with h5py.File(sys.argv[1] + "/frames.h5", "r") as f:
    stored = [float(f["frames"][k].attrs["time"]) for k in sorted(f["frames"])]
assert s["completed"] is False and s["frames"] == len(stored) == len(times), (s["frames"], len(stored), len(times))
assert times == stored, "the index's times are not the stored frames'"
print(f"ok   a run stopped by SIGINT at {stored[-1]:.3f} s lists all {len(times)} of its frames in frames.xdmf")
PY
echo "ok   run folder contract"
