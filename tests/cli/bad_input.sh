#!/usr/bin/env bash
# Bad input at the command line: a clear one-line message, a non-zero exit, and no run folder.
set -u
slosh=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0
good="$work/good.toml"
cp "$(dirname "$0")/small-tank.toml" "$good"

expect_error() {  # name, expected text, args...
  local name=$1 text=$2; shift 2
  local out="$work/out-$name"
  local msg rc
  msg=$("$slosh" run "$@" --out "$out" -q 2>&1); rc=$?
  if [ "$rc" -ne 2 ]; then echo "FAIL $name: exit $rc, not 2 (bad input)"; fail=1; return; fi
  if ! grep -q -- "$text" <<<"$msg"; then echo "FAIL $name: message '$msg' lacks '$text'"; fail=1; return; fi
  if [ "$(wc -l <<<"$msg")" -ne 1 ]; then echo "FAIL $name: message is not one line: $msg"; fail=1; return; fi
  if [ -e "$out" ]; then echo "FAIL $name: left a run folder behind"; fail=1; return; fi
  echo "ok   $name: $msg"
}

# A wall named "particles" would share its name with the particles' grid in frames.xdmf.
sed 's/shape = "box"/name = "particles"\nshape = "box"/' "$good" > "$work/wall-particles.toml"
expect_error wall-named-particles 'walls.0.name = "particles" is the name of the particles' "$work/wall-particles.toml"
sed 's/l0 = 0.02/l0 = 0/' "$good" > "$work/l0.toml"
expect_error l0-zero "simulation.l0" "$work/l0.toml"
sed 's/end_time = 0.05/end_time = 0.05\nbogus = 1/' "$good" > "$work/unknown.toml"
expect_error unknown-key "unknown key 'simulation.bogus'" "$work/unknown.toml"
printf '[simulation\nl0 = 1\n' > "$work/malformed.toml"
expect_error malformed "malformed TOML" "$work/malformed.toml"
# A key given twice named its first line (toml11 points at both); the second is the one to fix.
sed 's/end_time = 0.05/end_time = 0.05\nl0 = 0.01/' "$good" > "$work/twice.toml"
expect_error key-twice 'twice.toml:6; it was first given at line 4: a key appears once in a table' "$work/twice.toml"
expect_error missing-scene "scene file not found" "$work/none.toml"
sed 's/kind = "tank"/kind = "box"\nmin = [0.1, 0.0]\nmax = [0.3, 0.1]/; /fill_height/d' "$good" > "$work/outside.toml"
expect_error fluid-outside "reaches outside the tank" "$work/outside.toml"
expect_error bad-set "KEY=VALUE" "$good" --set simulation.l0
expect_error lid "reaches the top of the tank" "$good" --set fluid.region.fill_height=0.2
sed 's/^\[\[walls\]\]/[[walls]]\nname = "tank"/' "$good" > "$work/names.toml"
printf '[[walls]]\nname = "tank"\nshape = "box"\nmin = [0.05, 0.02]\nmax = [0.1, 0.05]\n' >> "$work/names.toml"
expect_error same-name "is taken by an earlier wall" "$work/names.toml"
{ cat "$good"; printf '[[probes]]\nname = "far"\nposition = [3.0, 0.0]\n'; } > "$work/far-probe.toml"
expect_error probe-outside "probe 'far' lies outside the walls" "$work/far-probe.toml"
# 4 cm past the wall at re = 4.2 cm: the nearest fluid is 5 cm away, beyond the probe's reach.
{ cat "$good"; printf '[[probes]]\nname = "near"\nposition = [0.24, 0.05]\n'; } > "$work/near-probe.toml"
expect_error probe-just-outside "probe 'near' lies outside the walls" "$work/near-probe.toml"
{ cat "$good"; printf '[[probes]]\nname = "far_gauge"\nkind = "wave_gauge"\nstart = [0.5, 0.0]\nend = [0.5, 0.3]\n'; } > "$work/far-gauge.toml"
expect_error gauge-outside "probe 'far_gauge' lies outside the walls" "$work/far-gauge.toml"
printf '0,0,0,0,0,0,0\n1,0,0,0,5,0,0\n' > "$work/roll.csv"   # time x y z roll pitch yaw: a 5-degree roll
sed 's/^max = \[0.2, 0.2\]/max = [0.2, 0.2]\n[walls.motion]\nkind = "tabulated"\nfile = "roll.csv"/' "$good" > "$work/roll-2d.toml"
expect_error roll-in-2d "leaves the xy plane of a 2D scene" "$work/roll-2d.toml"
# Options CLI11 refuses: exit 2 as for a bad scene, with a message that says what is wanted.
expect_option_error() {  # name, expected text, args...
  local name=$1 text=$2; shift 2
  local msg rc
  msg=$("$slosh" "$@" 2>&1); rc=$?
  if [ "$rc" -ne 2 ]; then echo "FAIL $name: exit $rc, not 2"; fail=1; return; fi
  if ! grep -q -- "$text" <<<"$msg"; then echo "FAIL $name: message '$msg' lacks '$text'"; fail=1; return; fi
  echo "ok   $name: $(head -1 <<<"$msg")"
}
expect_option_error threads-zero "greater than 0, got '0'" run "$good" --threads 0 --out "$work/t0"
expect_option_error unknown-option "no-such-option" run "$good" --no-such-option
expect_option_error no-scene "SCENE" run
[ -e "$work/t0" ] && { echo "FAIL threads-zero: left a run folder behind"; fail=1; }
expect_option_error empty-out "an empty path" run "$good" --out ""
# Values far outside what a run can use, refused before anything runs. An output interval near zero
# never let the output clock move on (the run hung, deaf to SIGTERM); a tiny dt cap blew a tank at
# rest up; a 64-bit integer was cut to 32 bits; an empty file path, a device as a mesh, a scene name
# that leaves runs/, and a domain too large for the neighbour grid (a mesh in millimetres) each
# ended in a raw library error, a hang or a silently odd run.
expect_error frame-interval-tiny "output.frame_interval = 1e-300 must be a time of at least 1e-06 s" "$good" --set output.frame_interval=1e-300
expect_error probe-interval-tiny "output.probe_interval = 1e-09 must be a time of at least 1e-06 s" "$good" --set output.probe_interval=1e-9
expect_error dt-max-tiny "simulation.dt_max = 1e-12 is not allowed: must be 0 (the gravity-wave bound) or at least 1e-06 s" "$good" --set simulation.dt_max=1e-12
# A tank outline that crosses itself ran (a bow-tie: the pressure solve missed its tolerance, exit
# 0); one with no area got a message about its fill; a repeated vertex is an edge of no length.
sed 's/^shape = "box"/shape = "polygon"/; s/^min = .*$//; s/^max = \[0.2, 0.2\]/vertices = [[0.0, 0.0], [0.2, 0.0], [0.0, 0.2], [0.2, 0.2]]/' "$good" > "$work/bowtie.toml"
expect_error outline-crosses "its outline crosses itself (the edge from vertex 1 and the edge from vertex 3 meet)" "$work/bowtie.toml"
sed 's/^shape = "box"/shape = "polygon"/; s/^min = .*$//; s/^max = \[0.2, 0.2\]/vertices = [[0.0, 0.0], [0.1, 0.0], [0.2, 0.0]]/' "$good" > "$work/flat.toml"
expect_error outline-no-area "its outline encloses no area" "$work/flat.toml"
sed 's/^shape = "box"/shape = "polygon"/; s/^min = .*$//; s/^max = \[0.2, 0.2\]/vertices = [[0.0, 0.0], [0.2, 0.0], [0.2, 0.0], [0.2, 0.2], [0.0, 0.2]]/' "$good" > "$work/repeat.toml"
expect_error outline-repeat "vertices 1 and 2 are the same point" "$work/repeat.toml"
# A shaker faster than the step (a 1 ms period at steps of 3 ms) ran to its end, exit 0; a period of
# 1e-300 s and a ramp of 1e-300 s stopped at step 1 on NaN; gravity of 1e300 m/s^2 gave messages
# with heights of 0 m.
shake() {  # kind-specific lines of a sinusoidal translation of the tank
  sed 's/^max = \[0.2, 0.2\]/max = [0.2, 0.2]\n[walls.motion]\nkind = "sinusoidal_translation"\ndirection = [1.0, 0.0]\namplitude = 0.01/' "$good"
  printf '%s\n' "$@"
}
shake 'period = 0.001' > "$work/fast-shaker.toml"
expect_error shaker-too-fast "fast-shaker.toml:20: motion 'sinusoidal_translation': its period / 20 steps = 0.001 s / 20 = 5e-05 s caps the time step" "$work/fast-shaker.toml"
shake 'period = 1.0' 'start = 0.01' 'phase_deg = 90.0' > "$work/late-phase.toml"
expect_error late-phase-jump "the wall would jump by 1 of the amplitude at once: give a ramp, or a phase of 0 or 180 degrees" "$work/late-phase.toml"
shake 'period = 1.0' 'ramp = 1e-300' > "$work/tiny-ramp.toml"
expect_error ramp-tiny "ramp = 1e-300 s is below 1e-06 s, the least step cap (dt_max, an output interval) a scene may write" "$work/tiny-ramp.toml"
expect_error gravity-zero "set simulation.gravity: simulation.gravity must not be zero" "$good" --set 'simulation.gravity=[0.0, 0.0]'
expect_error gravity-huge "set simulation.gravity: simulation.gravity has magnitude 1e+300 m/s^2, more than 10000 m/s^2" "$good" --set 'simulation.gravity=[0.0, -1e300]'
# A step cap far below the stable step blew a tank at rest up (exit 0, every pressure 0).
expect_error probe-interval-short "output.probe_interval = 5e-05 s caps the time step at 0.0035 of the time l0 / sqrt(2 g H)" "$good" --set output.probe_interval=5e-5
expect_error courant-small "model.courant = 0.01 caps the time step at 0.01 of the time l0 / sqrt(2 g H)" "$good" --set model.courant=0.01
expect_error viscous-step-short "the viscous step model.viscous_dt_ratio l0^2 / fluid.viscosity" "$good" --set model.viscous_dt_ratio=1e-7
expect_error integer-range "dimension = 4294967298 is out of range" "$good" --set dimension=4294967298
expect_error name-escapes 'name = "../escaped" names the default run folder' "$good" --set 'name="../escaped"'
sed 's/^max = \[0.2, 0.2\]/max = [1e4, 1e4]/; s/kind = "tank"/kind = "box"\nmin = [0.0, 0.0]\nmax = [0.1, 0.1]/; /fill_height/d' "$good" > "$work/huge.toml"
expect_error domain-huge "cells of the neighbour search" "$work/huge.toml"
printf 'format = 1\ndimension = 3\n[simulation]\nl0 = 0.04\nend_time = 0.01\n[fluid.region]\nkind = "tank"\nfill_height = 0.12\n[[walls]]\nshape = "mesh"\nfile = ""\n' > "$work/empty-file.toml"
expect_error mesh-file-empty "walls.0.file is empty" "$work/empty-file.toml"
sed 's#file = ""#file = "/dev/zero"#' "$work/empty-file.toml" > "$work/device.toml"
expect_error mesh-file-device "/dev/zero: is not a regular file" "$work/device.toml"
expect_option_error check-mesh-device "/dev/zero: is not a regular file" check-mesh /dev/zero
expect_option_error render-nan-position "must be a finite number, got 'nan'" render "$work" --position nan,0,0
expect_option_error render-nan-fov "must be a finite number, got 'nan'" render "$work" --fov nan
expect_option_error check-mesh-nan-fill "must be a finite number, got 'nan'" check-mesh /dev/zero --fill-height nan
expect_option_error check-mesh-empty-repair "must name a file" check-mesh /dev/zero --repair ""
"$slosh" run --help > /dev/null || { echo "FAIL run --help"; fail=1; }
# --version names the build: the version and the commit it was built from.
version=$("$slosh" --version) && grep -Eq '^slosh [0-9]+\.[0-9]+\.[0-9]+ \((commit [0-9a-f]{12}|unknown commit)' <<<"$version" \
  && echo "ok   --version: $version" || { echo "FAIL --version: '$version'"; fail=1; }
exit $fail
