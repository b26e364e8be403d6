#!/usr/bin/env bash
# tests/sil/test_sil_push.sh — a walk driven by commands on the simulated robot, in process
# (walksim --inproc --push: the controller tick and the ODE robot in one process, the same
# frames handed over in memory; seconds, not minutes, and no CAN needed). The controller
# starts on an empty step file, stands, and walks only what it is handed while it runs,
# through ctrl_push_steps / ctrl_walk_stop: the calls walkctl makes for accepted commands.
#  1. start, forward, turn, stop: 4 steps of 0.1 m, 4 steps of 0.05 m turning 0.2 rad, a stop;
#     the robot walks them and comes to rest: pelvis forward, turned 0.8 rad within 5 deg, no
#     fall; the first foot lifts within 0.3 .. 0.6 s of the first command (measured 0.53 s: at
#     rest the walk starts at the command although the legs' ZMP compensation has sampled the
#     rest 0.8 s ahead, gait_restart_at / mbzmp_rewind; the pattern's lift-off comes after the
#     start's shift, 0.375 s, and its double support, 0.1 s; the sole leaves the ground 57 ms
#     later; before the restart at the command it was 1.33 s).
#  2. commands at random instants (a step at a time, at rest, with steps under way, after the
#     queue ran dry) walk as cleanly as the same steps queued before the start, and end where
#     they do (within 3 cm and 3 deg: the pushed walk has steps in place where the queue ran dry).
set -u
cd "$(dirname "$0")/../.." || exit 1
W=${BUILDDIR:-build}/walksim
pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; }
[ -x "$W" ] || { fail "sil-push: $W is not built"; exit 0; }
dir=$(mktemp -d /tmp/stride-sil-push.XXXXXX)
trap 'rm -rf "$dir"' EXIT
echo "# no steps of its own: the walk is the commands'" >"$dir/none.txt"
. tests/sil/json_get.sh
val() { json_get "$1" "$2"; }
# healthy RESULTS.json: prints nothing and exits 0, or prints what is wrong
healthy() {
  awk -v f="$(val "$1" fell)" -v n="$(val "$1" nan_count)" -v t="$(val "$1" tilt_max_rad)" \
      -v s="$(val "$1" foot_sep_min_m)" -v c="$(val "$1" foot_collisions)" -v e="$(val "$1" all_exited)" 'BEGIN {
    if (f != 0 || n != 0 || c != 0 || e != 1 || !(t < 3 * 3.14159265 / 180) || !(s > 0.01)) {
      printf "fell %s, NaN %s, tilt %s rad, min foot sep %s m, collisions %s, all exited %s", f, n, t, s, c, e; exit 1 } }'
}

# 1. start, forward, turn, stop
{ for i in 1 2 3 4; do echo "3.1 step 0.1 0 0"; done
  for i in 1 2 3 4; do echo "3.2 step 0.05 0 0.2"; done
  echo "8.1 stop"; } >"$dir/cmds.txt"
"$W" --inproc --steps "$dir/none.txt" --push "$dir/cmds.txt" --results "$dir/a.json" --traj "$dir/a.csv" \
  --traj-every 1 --max-s 60 >"$dir/a.out" 2>"$dir/a.err"
rc=$?
h=$(healthy "$dir/a.json")
if [ $rc -eq 0 ] && [ -z "$h" ] && grep -q 'controller ended in done\|controller ended in exit, fault none' "$dir/a.err"; then
  pass "sil-push: start, forward, turn, stop walked and ended normally ($(tail -n 1 "$dir/a.out" | sed 's/.*closure/closure/'))"
else
  fail "sil-push: start, forward, turn, stop" "exit $rc, ${h:-healthy}; $(grep -v 'push at' "$dir/a.err" | tail -n 2 | tr '\n' ' ')"
fi
yt=$(val "$dir/a.json" yaw_turned_rad)
dx=$(awk -v a="$(val "$dir/a.json" final_x_m)" -v b="$(val "$dir/a.json" start_x_m)" 'BEGIN { printf "%.3f", a - b }')
if awk -v y="$yt" -v d="$dx" 'BEGIN { e = y - 0.8; exit !(e < 0.0873 && e > -0.0873 && d > 0.4) }'; then
  pass "sil-push: turned $yt rad (0.8 commanded, within 5 deg), pelvis $dx m forward of its start (0.4 + 0.2 commanded)"
else
  fail "sil-push: turn and forward" "turned '$yt' rad (want 0.8 +- 0.0873), forward '$dx' m (want > 0.4)"
fi
# the first lift-off (a sole out of contact) after the first command at 3.1 s
lift=$(awk -F, 'NR > 1 && NF == 29 && $1 > 3.1 && ($19 == 0 || $20 == 0) { print $1; exit }' "$dir/a.csv")
if [ -n "$lift" ] && awk -v l="$lift" 'BEGIN { exit !(l >= 3.4 && l <= 3.7) }'; then
  pass "sil-push: the first foot lifted at $lift s, $(awk -v l="$lift" 'BEGIN { printf "%.3f", l - 3.1 }') s after the first command (the start's shift and double support)"
else
  fail "sil-push: first lift-off" "at '${lift:-never}' s, want 3.4 .. 3.7 s (command at 3.1 s)"
fi

# 2. commands at random instants against the same steps queued up front
for seed in 3 7 11; do
  awk -v s=$seed 'BEGIN { srand(s); t = 3.0; for (i = 0; i < 14; i++) { t += rand() * 0.9
      printf "%.3f step %.3f %.3f %.3f\n", t, (rand() - 0.3) * 0.25, (rand() - 0.5) * 0.04, (rand() - 0.5) * 0.4 }
    printf "%.3f stop\n", t + rand() }' >"$dir/r$seed.txt"
  awk '$2 == "step" { print $3, $4, $5 }' "$dir/r$seed.txt" >"$dir/q$seed.txt"
  "$W" --inproc --steps "$dir/none.txt" --push "$dir/r$seed.txt" --results "$dir/r$seed.json" --max-s 80 \
    --quiet >/dev/null 2>"$dir/r$seed.err"
  rc=$?
  "$W" --inproc --steps "$dir/q$seed.txt" --results "$dir/q$seed.json" --max-s 80 --quiet >/dev/null 2>&1
  rq=$?
  h=$(healthy "$dir/r$seed.json")
  d=$(awk -v x="$(val "$dir/r$seed.json" final_x_m)" -v y="$(val "$dir/r$seed.json" final_y_m)" \
          -v w="$(val "$dir/r$seed.json" final_yaw_rad)" -v qx="$(val "$dir/q$seed.json" final_x_m)" \
          -v qy="$(val "$dir/q$seed.json" final_y_m)" -v qw="$(val "$dir/q$seed.json" final_yaw_rad)" 'BEGIN {
      if (qx == "" || x == "") exit 1; e = w - qw; if (e < 0) e = -e
      printf "%.4f %.4f %.3f %.3f %.3f %.3f", sqrt((x - qx)^2 + (y - qy)^2), e, x, y, qx, qy }') || d=
  if [ $rc -eq 0 ] && [ $rq -eq 0 ] && [ -z "$h" ] && [ -n "$d" ] &&
     awk -v s="$d" 'BEGIN { split(s, a, " "); exit !(a[1] < 0.03 && a[2] < 0.0524) }'; then
    set -- $d
    pass "sil-push: random commands (seed $seed, 14 steps): ends at ($3, $4), queued up front ($5, $6): $1 m, $2 rad apart; tilt $(val "$dir/r$seed.json" tilt_max_rad) rad"
  else
    fail "sil-push: random commands (seed $seed)" "exit $rc / $rq (queued), ${h:-healthy}, pose apart (m, rad, x, y, qx, qy) '${d:-?}'; $(grep -v 'push at' "$dir/r$seed.err" | tail -n 1)"
  fi
done

# bad schedules are refused with the line, nothing run
printf '3.0 step 0.1 0 0\n2.0 step 0.1 0 0\n' >"$dir/bad1.txt"
printf '3.0 step nan 0 0\n' >"$dir/bad2.txt"
printf '3.0 stop\n4.0 step 0.1 0 0\n' >"$dir/bad3.txt"
printf '3.0 jump 0.1 0 0\n' >"$dir/bad4.txt"
for b in 1 2 3 4; do
  "$W" --inproc --steps "$dir/none.txt" --push "$dir/bad$b.txt" >"$dir/o" 2>"$dir/e"
  rc=$?
  if [ $rc -eq 2 ] && grep -q "line [12]" "$dir/e" && [ ! -s "$dir/o" ]; then
    pass "sil-push: refuses bad schedule $b ($(head -n 1 "$dir/e"))"
  else
    fail "sil-push: bad schedule $b" "exit $rc, '$(head -n 1 "$dir/e")'"
  fi
done
"$W" --can vcan0 --steps "$dir/none.txt" --push "$dir/cmds.txt" >"$dir/o" 2>"$dir/e"
[ $? -eq 2 ] && pass "sil-push: --push without --inproc refused ($(head -n 1 "$dir/e"))" ||
  fail "sil-push: --push without --inproc" "$(head -n 1 "$dir/e")"
