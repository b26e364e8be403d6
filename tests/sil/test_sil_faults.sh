#!/usr/bin/env bash
# tests/sil/test_sil_faults.sh — CAN faults and dead drives on the simulated robot, in process
# (walksim --inproc --world FILE: the controller tick and the ODE robot in one process, the
# frames of both directions through the world file's CAN faults, sim_canfault.h). What the
# controller does follows from firmware/core/ctrl.c: a joint whose reply is missing 5 ticks in a
# row latches damping (stale-reply), an error frame reporting bus-off latches it at once
# (bus-off), other error frames and undecodable frames are counted and ignored.
#  1. 1% of the frames dropped on every bus, both ways (seed 1): the straight walk is walked
#     through, no fault. A joint misses its reply when its command or its reply is lost
#     (p = 1 - 0.99^2 = 2%), so 5 in a row is 0.02^5 = 3e-9 per joint-tick: over the 132000
#     joint-ticks of the walk 4e-4 latches are expected (seeds 1..9 all walk through; with the
#     former 3 ticks, 0.02^3 = 8e-6, about 1 latch was expected and seeds 2, 5, 6, 8 latched).
#  2. the same seed twice: the same results, key for key (wall times aside).
#  3. corrupted frames (0.1% of every bus, both ways) and error-warning frames (1% of the ticks):
#     every corrupted frame to the controller is counted by its decoder (rx_garbage), every
#     corrupted command by the drives (frames_bad), every error frame by the controller; no
#     fault, and the walk ends within 5 mm of the fault-free one.
#  4. l_knee's drive silent from 5.0 s (mid-walk): stale-reply on joint 3 exactly 5 ticks later
#     (its last reply is to tick 4999: missing at ticks 5001 .. 5005), the robot damped and
#     its drives switched off with no body but the feet touching the ground.
#  5. bus 1 bus-off from 5.0 s for 0.2 s: bus-off on bus 1 latched 1 tick later (the error frame
#     reaches the controller's next tick), no body touches.
#  6. replies held back by 1 tick on every drive: the controller cannot tell them from fresh
#     ones (no stale tick, no fault), it acts on 1-tick-old angles.
set -u
cd "$(dirname "$0")/../.." || exit 1
W=${BUILDDIR:-build}/walksim
pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; }
[ -x "$W" ] || { fail "sil-faults: $W is not built"; exit 0; }
dir=$(mktemp -d /tmp/stride-sil-faults.XXXXXX)
trap 'rm -rf "$dir"' EXIT
. tests/sil/json_get.sh
val() { json_get "$1" "$2"; }
# run NAME SCENARIO WORLD-TEXT: walksim into $dir/NAME.{json,out,err}; returns walksim's status
run() {
  printf '%b' "$3" >"$dir/$1.wf"
  "$W" --inproc --scenario "$2" --world "$dir/$1.wf" --results "$dir/$1.json" --max-s 30 --quiet \
    >"$dir/$1.out" 2>"$dir/$1.err"
}
# per-bus counts of a run, the non-zero ones: "bus 0: dropped D delayed ...; bus 1: ..."
buses() {
  python3 -c '
import json, sys
with open(sys.argv[1]) as f:
    per_bus = json.load(f)["can_faults"]
print("; ".join("bus %s:%s" % (b["bus"], "".join(" %s %s" % (k, v) for k, v in b.items() if k != "bus" and v != 0))
                for b in per_bus), end="")
' "$1" 2>/dev/null
}

run base straight "# the perfect robot\n"
bx=$(val "$dir/base.json" final_x_m); by=$(val "$dir/base.json" final_y_m)
brms=$(val "$dir/base.json" com_rms_m)

# 1. 1% drop on every bus
run drop straight "seed 1\ncan bus=all drop=0.01\n"
rc=$?
f=$(val "$dir/drop.json" ctrl_fault); d=$(val "$dir/drop.json" can_dropped)
if [ $rc -eq 0 ] && [ "$f" = none ] && [ "$(val "$dir/drop.json" fell)" = 0 ] &&
   [ "$(val "$dir/drop.json" body_touch_ticks)" = 0 ] && awk -v d="$d" 'BEGIN { exit !(d > 2000 && d < 3400) }'; then
  pass "sil-faults: 1% drop on every bus walked through, fault none; $d frames dropped ($(buses "$dir/drop.json")); controller's stale joint-ticks $(val "$dir/drop.json" ctrl_stale_joint_ticks); $(sed 's/.*scenario straight  //' "$dir/drop.out")"
else
  fail "sil-faults: 1% drop" "exit $rc, fault '$f' at $(val "$dir/drop.json" ctrl_fault_t_s) s, dropped '$d' (want 2000..3400: 1% of ~270000 frames), fell $(val "$dir/drop.json" fell); $(cat "$dir/drop.out")"
fi

# 2. the same seed twice
run drop2 straight "seed 1\ncan bus=all drop=0.01\n"
strip() { grep -vE '"(wall_s|realtime_factor|ode_wall_s|ode_share|world)"' "$1"; }
if [ -s "$dir/drop2.json" ] && cmp -s <(strip "$dir/drop.json") <(strip "$dir/drop2.json") && cmp -s "$dir/drop.out" "$dir/drop2.out"; then
  pass "sil-faults: the same seed twice gives the same results ($(strip "$dir/drop.json" | wc -l) keys, the summary identical)"
else
  fail "sil-faults: same seed twice" "$(diff <(strip "$dir/drop.json") <(strip "$dir/drop2.json") | head -n 4 | tr '\n' ' ')"
fi

# 3. corrupted frames and error frames
run corrupt straight "seed 3\ncan bus=all corrupt=0.001 error=0.01\n"
rc=$?
c=$(val "$dir/corrupt.json" can_corrupted); ct=$(val "$dir/corrupt.json" can_corrupted_to_ctrl)
g=$(val "$dir/corrupt.json" ctrl_rx_garbage); fb=$(val "$dir/corrupt.json" frames_bad)
e=$(val "$dir/corrupt.json" can_error_frames); re=$(val "$dir/corrupt.json" ctrl_rx_err_frames)
f=$(val "$dir/corrupt.json" ctrl_fault)
dd=$(awk -v x="$(val "$dir/corrupt.json" final_x_m)" -v y="$(val "$dir/corrupt.json" final_y_m)" -v bx="$bx" -v by="$by" \
  'BEGIN { printf "%.4f", sqrt((x - bx)^2 + (y - by)^2) }')
if [ $rc -eq 0 ] && [ "$f" = none ] && [ "${ct:-0}" -gt 0 ] && [ "$g" = "$ct" ] && [ "$fb" = $((c - ct)) ] &&
   [ "${e:-0}" -gt 0 ] && [ "$re" = "$e" ] && awk -v d="$dd" 'BEGIN { exit !(d < 0.005) }'; then
  pass "sil-faults: $c corrupted frames ($ct to the controller, all counted as garbage by its decoder; $fb to the drives, all refused) and $e error frames (all counted) change nothing: fault none, end $dd m from the fault-free walk's, COM rms $(val "$dir/corrupt.json" com_rms_m) m (fault-free $brms m)"
else
  fail "sil-faults: corrupted and error frames" "exit $rc, fault '$f', corrupted $c (to ctrl $ct) vs ctrl garbage $g, to drives $((c - ct)) vs frames_bad $fb, error frames $e vs ctrl $re, end $dd m from fault-free (want < 0.005)"
fi

# 4. a silent drive mid-walk
run silent straight "drive joint=l_knee silent=5.0\n"
rc=$?
f=$(val "$dir/silent.json" ctrl_fault); fj=$(val "$dir/silent.json" ctrl_fault_joint); ft=$(val "$dir/silent.json" ctrl_fault_t_s)
lat=$(awk -v t="$ft" 'BEGIN { printf "%.0f", (t - 5.0) / 0.001 }')
bt=$(val "$dir/silent.json" body_touch_ticks)
if [ $rc -eq 0 ] && [ "$f" = stale-reply ] && [ "$fj" = 3 ] && [ "$lat" = 5 ] && [ "$bt" = 0 ] &&
   [ "$(val "$dir/silent.json" all_exited)" = 1 ] && [ "$(val "$dir/silent.json" damping_t_s)" = "$ft" ]; then
  pass "sil-faults: l_knee silent from 5.0 s: stale-reply on joint $fj at $ft s ($lat ticks), damping sent then, drives off, no body touched the ground (body_touch_ticks $bt, pelvis min $(val "$dir/silent.json" pelvis_z_min_m) m)"
else
  fail "sil-faults: silent drive" "exit $rc, fault '$f' joint '$fj' at '$ft' s ($lat ticks, want stale-reply on 3 after 5), body touches '$bt' (first $(val "$dir/silent.json" first_touch_body)), all exited $(val "$dir/silent.json" all_exited)"
fi

# 5. bus-off
run busoff straight "can bus=1 busoff=5.0,0.2\n"
rc=$?
f=$(val "$dir/busoff.json" ctrl_fault); fb=$(val "$dir/busoff.json" ctrl_fault_bus); ft=$(val "$dir/busoff.json" ctrl_fault_t_s)
lat=$(awk -v t="$ft" 'BEGIN { printf "%.0f", (t - 5.0) / 0.001 }')
bt=$(val "$dir/busoff.json" body_touch_ticks)
if [ $rc -eq 0 ] && [ "$f" = bus-off ] && [ "$fb" = 1 ] && [ "$lat" = 1 ] && [ "$bt" = 0 ] &&
   [ "$(val "$dir/busoff.json" can_busoff_ticks)" = 200 ]; then
  pass "sil-faults: bus 1 off from 5.0 s for 0.2 s: bus-off on bus $fb at $ft s ($lat tick), $(val "$dir/busoff.json" can_busoff_ticks) silent ticks, $(val "$dir/busoff.json" can_error_frames) error frames (bus-off, restarted), the bus's drives without commands tripped their watchdogs ($(val "$dir/busoff.json" watchdog_trips)), no body touched the ground"
else
  fail "sil-faults: bus-off" "exit $rc, fault '$f' bus '$fb' at '$ft' s ($lat ticks, want bus-off on 1 after 1), bus-off ticks $(val "$dir/busoff.json" can_busoff_ticks) (want 200), body touches '$bt'"
fi

# 6. late replies
run late straight "drive joint=all late=1\n"
rc=$?
f=$(val "$dir/late.json" ctrl_fault); st=$(val "$dir/late.json" ctrl_stale_joint_ticks)
walk() { sed -E 's/.*s  (pelvis .* deg) \(vs start\).*(COM rms [^ ]+ m).*/\1, \2/' "$1"; }
if [ $rc -eq 0 ] && [ "$f" = none ] && [ "$st" = 0 ] && [ "$(val "$dir/late.json" can_delayed)" = 0 ]; then
  pass "sil-faults: replies 1 tick late on every drive go unnoticed (fault none, stale joint-ticks 0): the controller acts on 1-tick-old angles: $(walk "$dir/late.out") (fault-free: $(walk "$dir/base.out"))"
else
  fail "sil-faults: late replies" "exit $rc, fault '$f', stale joint-ticks '$st'"
fi
