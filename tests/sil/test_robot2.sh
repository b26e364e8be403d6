#!/usr/bin/env bash
# tests/sil/test_robot2.sh — the second robot (firmware/robots/biped35: 1.20 m, 35 kg) walks the
# straight and circle scenarios in process (walksim --inproc: the controller tick and the
# simulated drives on the in-memory bus) with the acceptance of the paper's robot
# (tests/sil/test_sil_straight.sh, test_sil_circle.sh: no fall, tilt, clearance, COM within 3 cm
# RMS of the pattern, closure), and its table is its own: robotgen's posture from its geometry.
# Its walksim ($BUILDDIR/robot2/walksim, `make all`) is made here if it is missing or stale
# (about 2 s over a built tree). Cost: about 6 s of CPU (four walks, two of them with
# tests/soak/typical.world; 54 s simulated, 5 s).
set -u
cd "$(dirname "$0")/../.." || exit 1
. tests/sil/sil_scenario_lib.sh
B=${BUILDDIR:-build}
w=$B/robot2/walksim
if ! make --no-print-directory -s BUILDDIR="$B" "$w" > /tmp/stride-robot2-make.$$ 2>&1; then
  sed 's/^/  | /' /tmp/stride-robot2-make.$$ | tail -n 20
  rm -f /tmp/stride-robot2-make.$$
  fail "robot2: make $w failed (above)"
  exit 0
fi
rm -f /tmp/stride-robot2-make.$$
pass "robot2: $w built from firmware/robots/biped35"

# The table is the second robot's: its posture by the rule of firmware/core/posture.h
# (worked out in robot.urdf's comment), not the paper's.
t=$B/robot2/gen/robot_table.c
tv() { sed -n "s/^ *\.$1 = \([-0-9.e+]*\),$/\1/p" "$t" | head -n 1; }
near() { # name got want tol
  if awk -v g="$2" -v w="$3" -v e="$4" 'BEGIN { d = g - w; if (d < 0) d = -d; exit !(g != "" && d <= e) }'; then
    pass "robot2: $1 $2 (wanted $3)"
  else fail "robot2: $1 = ${2:-missing}, wanted $3 +- $4"; fi
}
near total_mass_kg "$(tv total_mass_kg)" 35 1e-9
near stand_pelvis_z_m "$(tv stand_pelvis_z_m)" 0.575 1e-9
near stand_foot_y_m "$(tv stand_foot_y_m)" 0.081 1e-9
near stand_knee_rad "$(tv stand_knee_rad)" 0.8266 1e-4
near stand_com_z_m "$(tv stand_com_z_m)" 0.5913 1e-4
near max_hip_ankle_m "$(tv max_hip_ankle_m)" 0.5355 1e-9

# A posture record in the drive map replaces the computed posture, number for number.
B2=$(mktemp -d /tmp/stride-robot2-gen.XXXXXX)
{ cat firmware/robots/biped35/drives.txt
  echo "posture stand_pelvis_z_m 0.56 stand_com_z_m 0.58 stand_foot_y_m 0.085 stand_knee_rad 0.9 max_hip_ankle_m 0.53"
} > "$B2/drives.txt"
if "$B/host/robotgen" --robot firmware/robots/biped35/robot.urdf --drives "$B2/drives.txt" -o "$B2/t.c" 2> "$B2/err"; then
  t_keep=$t; t=$B2/t.c
  near "given stand_pelvis_z_m" "$(tv stand_pelvis_z_m)" 0.56 1e-12
  near "given stand_knee_rad" "$(tv stand_knee_rad)" 0.9 1e-12
  t=$t_keep
else fail "robot2: a drive map with a posture record refused: $(cat "$B2/err")"; fi
rm -rf "$B2"

simval() { awk -v k="$1" '$1 == k { print $2; exit }' "$dir/sim.kv"; }

dir=$(mktemp -d /tmp/stride-robot2.XXXXXX)
trap 'rm -rf "$dir"' EXIT

# A robot whose knees cannot bend to the posture its geometry gives is refused, by name, and no
# table is written (robotgen exit status 2).
sed 's|<limit lower="0" upper="2.2" effort="120"|<limit lower="0" upper="0.5" effort="120"|' \
  firmware/robots/biped35/robot.urdf > "$dir/stiff.urdf"
"$B/host/robotgen" --robot "$dir/stiff.urdf" --drives firmware/robots/biped35/drives.txt \
  -o "$dir/stiff.c" 2> "$dir/stiff.err"
rc=$?
if [ $rc -eq 2 ] && [ ! -e "$dir/stiff.c" ] && grep -q 'joint l_knee: the walking posture' "$dir/stiff.err"; then
  pass "robot2: knees limited to 0.5 rad refused: $(cat "$dir/stiff.err")"
else
  fail "robot2: knees limited to 0.5 rad: robotgen status $rc, '$(cat "$dir/stiff.err")', wanted 2, the knee named, no table"
fi
walk() { # scenario [world file]
  local name=$1 world=${2:-} tag=$1
  local wopt=()
  if [ -n "$world" ]; then wopt=(--world "$world"); tag=$name-$(basename "$world" .world); fi
  scen="$name${world:+ with $(basename "$world")}"
  local json=$dir/$tag.json
  if "$w" --inproc --scenario "$name" "${wopt[@]}" --results "$json" --quiet > "$dir/$tag.out" 2>&1 && [ -s "$json" ]; then
    pass "robot2: $scen: walksim --inproc finished ($(tail -n 1 "$dir/$tag.out" | sed 's/^walksim: //'))"
  else
    fail "robot2: $scen: walksim --inproc failed: $(tail -n 1 "$dir/$tag.out")"
    return 1
  fi
  # the checks below read the walk's top-level values, flattened once (one python3 start per
  # walk instead of one per check: sil_scenario_lib.sh's simval, overridden)
  python3 -c '
import json, sys
doc = json.load(open(sys.argv[1]), parse_float=str, parse_int=str)
for k, v in doc.items():
    if isinstance(v, str) and " " not in v:
        print(k, v)
' "$json" > "$dir/sim.kv" || { fail "robot2: $scen: results not JSON"; return 1; }
  check mass_kg 'v > 34.99 && v < 35.01' "the 35 kg robot walked"
  check all_exited 'v == 1' "every drive left motor mode at the end"
  if [ -z "$world" ]; then
    check lockstep_misses 'v == 0' "no lockstep miss"
    check frames_bad 'v == 0' "no malformed frame to a drive"
  else # the world's lost and corrupted frames: they happened, so the world was in the walk
    check frames_bad 'v > 0' "the world's corrupted frames reached the drives and were refused"
  fi
  check nan_count 'v == 0' "no NaN in the simulated state"
  check fell 'v == 0' "no fall"
  local zn; zn=$(simval pelvis_z_nominal_m)
  check pelvis_z_min_m "v > 0.8 * $zn" "pelvis above 80% of its nominal height"
  check tilt_max_rad 'v < 15 * 3.14159265 / 180' "torso tilt under 15 deg"
  check foot_collisions 'v == 0' "the feet never touch"
  check foot_sep_min_m 'v > 0' "smallest foot clearance positive"
  check watchdog_trips 'v == 0' "no drive watchdog trip"
  local we tr dt
  we=$(simval walk_end_t_s); tr=$(simval t_rest_s); dt=$(simval damping_t_s)
  if awk -v we="$we" -v tr="$tr" -v dt="$dt" 'BEGIN { exit !(we >= 0 && dt >= we + tr - 0.01) }'; then
    pass "robot2: $scen: damping only at the end (walk at rest $we s, rest $tr s, damping $dt s)"
  else
    fail "robot2: $scen: damping at $dt s before the end of the walk ($we s) + rest ($tr s)"
  fi
  sil_walk
  return 0
}

if walk straight; then
  sx=$(simval start_x_m); fx=$(simval final_x_m)
  if awk -v a="$sx" -v b="$fx" 'BEGIN { exit !(b - a > 1.0) }'; then
    pass "robot2: straight: walked forward $(awk -v a="$sx" -v b="$fx" 'BEGIN{printf "%.3f", b-a}') m"
  else fail "robot2: straight: forward travel $sx -> $fx m, wanted over 1.0 m (ten 0.15 m steps)"; fi
fi
if walk circle; then
  check closure_m 'v < 0.05' "back within 5 cm of the start"
  check closure_yaw_rad 'v < 5 * 3.14159265 / 180' "heading within 5 deg of the start"
  check yaw_turned_rad 'v > 1.9 * 3.14159265 || v < -1.9 * 3.14159265' "turned a full circle"
fi

# The same two walks with the imperfections of a real robot at their typical levels
# (tests/soak/typical.world: encoder and IMU noise, 0.5 deg a frame on the orientation, drive
# bandwidth and friction, CAN frames lost and corrupted): the torso feedback acts on the
# estimator's filtered orientation, not the IMU's raw frames (firmware/core/ctrl.c), and so the
# robot walks on (on the raw frames it fell on both, at about 5 and 6 s). Cost: about 2 s.
if walk straight tests/soak/typical.world; then
  sx=$(simval start_x_m); fx=$(simval final_x_m)
  if awk -v a="$sx" -v b="$fx" 'BEGIN { exit !(b - a > 1.0) }'; then
    pass "robot2: $scen: walked forward $(awk -v a="$sx" -v b="$fx" 'BEGIN{printf "%.3f", b-a}') m"
  else fail "robot2: $scen: forward travel $sx -> $fx m, wanted over 1.0 m"; fi
fi
if walk circle tests/soak/typical.world; then
  check closure_m 'v < 0.05' "back within 5 cm of the start"
  check closure_yaw_rad 'v < 5 * 3.14159265 / 180' "heading within 5 deg of the start"
  check yaw_turned_rad 'v > 1.9 * 3.14159265 || v < -1.9 * 3.14159265' "turned a full circle"
fi
