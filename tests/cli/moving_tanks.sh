#!/usr/bin/env bash
# Moving tanks end to end (CI-sized): the motion columns follow the prescribed motion, a tank-frame
# probe rides with the tank and reads hydrostatic pressure in uniform translation, nothing is lost,
# the wine glass seeds its cavity and runs, and bad motion input is refused with file and line.
set -u
slosh=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
root=$(cd "$(dirname "$0")/../.." && pwd)
fail=0
py=/usr/bin/python3

check_summary() {  # run folder, name
  grep -q '"completed": true' "$1/summary.json" || { echo "FAIL $2: did not complete"; fail=1; return; }
  grep -q '"particles_lost": 0' "$1/summary.json" || { echo "FAIL $2: particles lost"; fail=1; return; }
  grep -q '"nonfinite_particles": 0' "$1/summary.json" || { echo "FAIL $2: NaN"; fail=1; return; }
  echo "ok   $2: completed, nothing lost"
}

# 1. Surge: the tank.x column is A sin(2 pi t / T); gauges, loads and motion share probes.csv.
"$slosh" run "$root/scenarios/sloshing-surge-2d.toml" --out "$work/surge" -q --set simulation.l0=0.02 --set simulation.end_time=0.6
check_summary "$work/surge" surge-2d
head -1 "$work/surge/probes.csv" | grep -qx 'time,gauge_right,gauge_left,bottom_right,tank_load.fx,tank_load.fy,tank_load.mz,tank.x,tank.y,tank.angle_deg' \
  || { echo "FAIL surge: probes.csv header: $(head -1 "$work/surge/probes.csv")"; fail=1; }
# (An empty probes.csv compares nothing: the rows must cover the run, one per 0.005 s probe interval.)
awk -F, 'NR > 1 { e = $8 - 0.01 * sin(2 * 3.14159265358979 * $1 / 1.332); if (e < 0) e = -e; if (e > m) m = e; rows++ }
         END { if (rows < 120) { print "FAIL surge: " rows + 0 " rows in probes.csv over 0.6 s"; exit 1 }
               if (m > 1e-8) { print "FAIL surge: tank.x off the motion by " m " m"; exit 1 } print "ok   surge: tank.x follows A sin(2 pi t/T) to " m " m" }' \
  "$work/surge/probes.csv" || fail=1

# Roll (2D) and surge (3D) at CI resolutions: stable, nothing lost.
"$slosh" run "$root/scenarios/sloshing-roll-2d.toml" --out "$work/roll" -q --set simulation.l0=0.02 --set simulation.end_time=1.5
check_summary "$work/roll" roll-2d
"$slosh" run "$root/scenarios/sloshing-surge-3d.toml" --out "$work/surge3d" -q --set simulation.l0=0.025 --set simulation.end_time=0.3
check_summary "$work/surge3d" surge-3d

# 2. Uniform translation at 0.4 m/s for 1.5 s (0.6 m, further than the tank is wide): the probe in
# the tank frame keeps reading the floor's hydrostatic pressure; the same point fixed in the world
# is left behind (NaN: no fluid in reach).
"$slosh" run "$root/scenarios/hydrostatic-90-2d.toml" --out "$work/translate" -q --set simulation.l0=0.02 --set simulation.end_time=1.5 \
  --set 'walls.0.motion.kind="constant_velocity"' --set 'walls.0.motion.direction=[1.0, 0.0]' --set walls.0.motion.speed=0.4 \
  --set 'probes.0.frame="tank"'
check_summary "$work/translate" translate-2d
awk -F, 'NR > 1 && $1 >= 1.0 { s += $2; n++ } NR > 1 { last_x = $3 }
         END { if (n == 0) { print "FAIL translate: no probe rows after t = 1 s"; exit 1 }
               p = s / n; rel = (p - 3924) / 3924; if (rel < 0) rel = -rel;
               # rho g h within the l0/2h surface offset (2.5 % at l0 = 0.02 m) and 2.5 % more
               if (rel > 0.05) { print "FAIL translate: tank-frame probe " p " Pa, " rel * 100 " % from rho g h"; exit 1 }
               if (last_x < 0.59) { print "FAIL translate: tank.x ended at " last_x; exit 1 }
               print "ok   translate: tank-frame probe " p " Pa over [1, 1.5] s (" rel * 100 " % from rho g h), tank moved " last_x " m" }' \
  "$work/translate/probes.csv" || fail=1

# 2b. A small tank at rest that jumps to 20 m/s at 0.02 s (no ramp): its wall outruns the fluid's
# Courant bound, and at the step of a tank at rest it moved 2.9 l0 in one step; a particle left
# the domain 30 ms later. Each step now holds a wall's travel to engine::kWallStepReach l0.
{ sed 's/^end_time = 0.05/end_time = 0.06/' "$root/tests/cli/small-tank.toml"
  printf '[[walls.motion]]\nkind = "constant_velocity"\ndirection = [1.0, 0.0]\nspeed = 20.0\nstart = 0.02\n'; } > "$work/jump.toml"
"$slosh" run "$work/jump.toml" --out "$work/jump" -q 2>/dev/null || true
check_summary "$work/jump" jump-to-20-m-s

# 3. The wine glass at a CI resolution: its cavity holds about 57 mL, and it sloshes without loss.
"$slosh" run "$root/scenarios/wine-glass.toml" --out "$work/glass" -q --set simulation.l0=0.004 --set simulation.end_time=0.1
check_summary "$work/glass" wine-glass
awk -F: '/"particles"/ { n = $2 + 0; v = n * 0.004 ^ 3 * 1e6; seen = 1;
         if (v < 45 || v > 65) { print "FAIL glass: " n " particles hold " v " mL, not about 57"; exit 1 }
         print "ok   glass: " n " particles at l0 = 4 mm hold " v " mL" }
         END { if (!seen) { print "FAIL glass: summary.json has no particle count"; exit 1 } }' "$work/glass/summary.json" || fail=1

# 4. Bad motion input: one line naming the place, exit 2, no run folder.
expect_error() {  # name, expected text, args...
  local name=$1 text=$2; shift 2
  local out="$work/out-$name" msg rc
  msg=$("$slosh" run "$@" --out "$out" -q 2>&1); rc=$?
  if [ "$rc" -ne 2 ]; then echo "FAIL $name: exit $rc"; fail=1; return; fi
  if ! grep -q -- "$text" <<<"$msg"; then echo "FAIL $name: message '$msg' lacks '$text'"; fail=1; return; fi
  if [ -e "$out" ]; then echo "FAIL $name: left a run folder behind"; fail=1; return; fi
  echo "ok   $name: $msg"
}
scene="$root/scenarios/sloshing-surge-2d.toml"
expect_error motion-kind '"wobble" is not one of' "$scene" --set 'walls.0.motion.kind="wobble"'
expect_error motion-period "period must be > 0" "$scene" --set walls.0.motion.period=0
printf '0 0 0 0 0 0 0\n0.2 0 0 0 0 0 0\n0.1 0 0 0 0 0 0\n' > "$work/backwards.txt"
sed -e 's|kind = "sinusoidal_translation"|kind = "tabulated"|' -e "s|direction = \[1.0, 0.0\]|file = \"$work/backwards.txt\"|" \
    -e '/^amplitude = /d' -e '/^period = /d' "$scene" > "$work/tab.toml"
expect_error motion-table "backwards.txt:3: time 0.1 s does not increase" "$work/tab.toml"
expect_error probe-frame "names no wall" "$scene" --set 'probes.0.frame="lid"'
expect_error vessel-wall "names no wall" "$root/scenarios/wine-glass.toml" --set 'fluid.region.wall="cup"'
exit $fail
