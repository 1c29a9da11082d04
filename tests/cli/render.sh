#!/usr/bin/env bash
# slosh render at the command line (README "Rendering"): the default render of a run folder, frame
# selection, footage comparison, MP4 through ffmpeg, the benchmark, and bad input (one clear
# line, exit 2, no image left behind, under its final name or a temporary one).
set -u
slosh=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
root=$(cd "$(dirname "$0")/../.." && pwd)
fail=0
check() { if eval "$2"; then echo "ok   $1"; else echo "FAIL $1"; fail=1; fi; }

"$slosh" run "$root/scenarios/hydrostatic-90-2d.toml" --out "$work/run" -q \
  --set simulation.l0=0.04 --set simulation.end_time=0.05 --set output.frame_interval=0.02 || { echo "FAIL run"; exit 1; }

# OSMesa (and the LLVM behind it) is opened by the renderer, not at start: a run that renders
# nothing never loads it (the dynamic loader's own log names every library it maps).
LD_DEBUG=files "$slosh" run "$root/scenarios/hydrostatic-90-2d.toml" --out "$work/plain" -q \
  --set simulation.l0=0.04 --set simulation.end_time=0.01 2> "$work/ld-run.log" >/dev/null
check "a run without rendering does not load OSMesa" 'grep -q "file=" "$work/ld-run.log" && ! grep -q "libOSMesa" "$work/ld-run.log"'

# The default: every frame into RUN/render/frame-NNNNNN.png.
LD_DEBUG=files "$slosh" render "$work/run" -q 2> "$work/ld-render.log"
check "render opens OSMesa" 'grep -q "file=libOSMesa" "$work/ld-render.log"'
check "default render writes frame-000000.png" '[ -s "$work/run/render/frame-000000.png" ]'
check "one PNG per frame" '[ "$(ls "$work/run/render" | grep -c "^frame-[0-9]\{6\}\.png$")" -ge 3 ]'
check "PNG signature" '[ "$(head -c 8 "$work/run/render/frame-000000.png" | od -An -tx1 | tr -d " \n")" = "89504e470d0a1a0a" ]'
check "no temporary files" '! ls "$work/run/render" | grep -q tmp'

# Selection and options.
"$slosh" render "$work/run" -q --times 0.04 --out "$work/sel" --mode surface --field speed --walls edges
check "--times renders only the nearest frame" '[ "$(ls "$work/sel")" = "frame-000002.png" ]'
# Frames are unevenly spaced (the first step past each interval, then the end state at 0.05 s):
# a time between two frames, beyond half their mean gap from both, still has its nearest frame.
"$slosh" render "$work/run" -q --times 0.033 --out "$work/between"
check "--times between two frames renders the nearer" '[ "$(ls "$work/between")" = "frame-000002.png" ]'
"$slosh" render "$work/run" -q --every 2 --out "$work/every" --field free_surface
check "--every 2" '[ -e "$work/every/frame-000000.png" ] && [ ! -e "$work/every/frame-000001.png" ] && [ -e "$work/every/frame-000002.png" ]'

# Footage: our own render without overlays, read back as footage, must match itself (IoU near 1).
"$slosh" render "$work/run" -q --times 0.02 --out "$work/shots" --field none --no-time --no-colorbar --walls none --width 320 --height 240
printf 'file,time\nframe-000001.png,0.02\n' > "$work/shots/footage.csv"
"$slosh" render "$work/run" -q --footage "$work/shots/footage.csv" --mask-rule dark:0.6 --field none --walls none --no-time --no-colorbar --out "$work/cmp"
check "footage: side-by-side and overlay panels" '[ -s "$work/cmp/side-0000.png" ] && [ -s "$work/cmp/overlay-0000.png" ]'
check "footage: iou.csv header" 'head -1 "$work/cmp/iou.csv" | grep -qx "footage,time,frame,frame_time,render_pixels,footage_pixels,intersection,union,iou"'
check "footage: a render matches itself (IoU > 0.9)" 'awk -F, "NR == 2 { exit !(\$9 > 0.9) }" "$work/cmp/iou.csv"'

# MP4: a clear refusal without ffmpeg; with one on PATH it is called on exactly the frames.
mkdir -p "$work/empty"
msg=$(PATH="$work/empty" "$slosh" render "$work/run" -q --mp4 --out "$work/mp4" 2>&1); rc=$?
check "--mp4 without ffmpeg: exit 2 and says so ($msg)" '[ $rc -eq 2 ] && grep -q "ffmpeg is not on PATH" <<<"$msg"'
mkdir -p "$work/bin"
printf '#!/bin/sh\nfor a; do last=$a; done\necho fake > "$last"\n' > "$work/bin/ffmpeg"
chmod +x "$work/bin/ffmpeg"
PATH="$work/bin:$PATH" "$slosh" render "$work/run" -q --mp4 --out "$work/mp4"
check "--mp4 with ffmpeg writes frames.mp4" '[ -s "$work/mp4/frames.mp4" ] && [ ! -e "$work/mp4/frames.ffconcat" ]'

# slosh run --render writes the frames while simulating.
"$slosh" run "$root/scenarios/hydrostatic-90-2d.toml" --out "$work/live" -q --render \
  --set simulation.l0=0.04 --set simulation.end_time=0.03 --set output.frame_interval=0.02
check "run --render writes one PNG per frame" '[ -s "$work/live/render/frame-000000.png" ] && [ -s "$work/live/render/frame-000001.png" ]'

# The benchmark runs (tiny).
out=$("$slosh" render-bench --particles 500 --repeat 1 --width 64 --height 36)
check "render-bench prints both modes" 'grep -q spheres <<<"$out" && grep -q surface <<<"$out"'

# Bad input.
expect_error() {  # name, expected text, folder that must hold no image, args...
  local name=$1 text=$2 clean=$3; shift 3
  local msg rc
  msg=$("$slosh" render "$@" 2>&1); rc=$?
  if [ "$rc" -ne 2 ]; then echo "FAIL $name: exit $rc ($msg)"; fail=1; return; fi
  if ! grep -q -- "$text" <<<"$msg"; then echo "FAIL $name: message '$msg' lacks '$text'"; fail=1; return; fi
  if [ "$(wc -l <<<"$msg")" -ne 1 ]; then echo "FAIL $name: message is not one line: $msg"; fail=1; return; fi
  if [ -d "$clean" ] && ls "$clean" | grep -q 'png'; then echo "FAIL $name: left images in $clean"; fail=1; return; fi
  echo "ok   $name: $msg"
}
expect_error missing-run "no such run folder" "$work/none" "$work/none"
mkdir -p "$work/notrun"
expect_error not-a-run "frames.h5: not found" "$work/notrun" "$work/notrun"
cp -r "$work/run" "$work/cut" && rm -rf "$work/cut/render"
truncate -s $(( $(stat -c %s "$work/cut/frames.h5") / 2 )) "$work/cut/frames.h5"
expect_error truncated-h5 "frames.h5: cannot be opened as HDF5" "$work/cut/render" "$work/cut"
expect_error unknown-field "field 'vorticity' is unknown" "$work/run/none" "$work/run" --field vorticity --out "$work/run/none"
expect_error far-time "no frame near t = 9" "$work/run/none" "$work/run" --times 9 --out "$work/run/none"
expect_error side-camera-2d "viewed from the front only" "$work/run/side" "$work/run" --camera side --out "$work/run/side"
[ -e "$work/run/side" ] && { echo "FAIL side-camera-2d: created its output folder"; fail=1; }
printf 'file,time\nbroken.png,0.02\n' > "$work/shots/bad.csv"
echo "not a png" > "$work/shots/broken.png"
expect_error bad-footage "broken.png: is neither PNG nor JPEG" "$work/badcmp" "$work/run" --footage "$work/shots/bad.csv" --out "$work/badcmp"
expect_error bad-mask-rule "mask rule 'grey' is not understood" "$work/badcmp" "$work/run" --footage "$work/shots/footage.csv" --mask-rule grey --out "$work/badcmp"
expect_error far-key-distance "mask rule 'key:0000ff:60' is not understood" "$work/badcmp" "$work/run" --footage "$work/shots/footage.csv" --mask-rule key:0000ff:60 --out "$work/badcmp"
printf 'file,time\nframe-000001.png,5\n' > "$work/shots/late.csv"
expect_error late-footage "late.csv: footage" "$work/badcmp" "$work/run" --footage "$work/shots/late.csv" --out "$work/badcmp"
"$slosh" render --help > /dev/null || { echo "FAIL render --help"; fail=1; }
exit $fail
