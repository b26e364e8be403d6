#!/usr/bin/env bash
# tests/sil/test_sil_stepadj.sh — the step adjustment (stepadj.h, walksim --step-adjust) on the
# simulated robot, in process (about 10 s of one core):
#  1. a push of 12 N s backward on the torso for 0.1 s in the double support of step 3 of a walk
#     of six 0.15 m steps: without the adjustment the robot falls; with it the capture point
#     leaves the sole, the next landings are re-planned by (42) from the estimate, and it walks
#     on;
#  2. the default walks with the adjustment on: straight and circle make no adjustment, so they
#     walk exactly as without it (the circle closed within 5 cm and 2 deg, no fall).
set -u
cd "$(dirname "$0")/../.." || exit 1
W=${BUILDDIR:-build}/walksim
pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; }
[ -x "$W" ] || { fail "sil-stepadj: $W is not built"; exit 0; }
dir=$(mktemp -d /tmp/stride-sil-stepadj.XXXXXX)
trap 'rm -rf "$dir"' EXIT
. tests/sil/json_get.sh
val() { json_get "$1" "$2"; }
# survived FILE: 0 when the run's results say it did not fall, touch the ground or latch a fault
survived() {
  [ "$(val "$1" fell)" = 0 ] && [ "$(val "$1" body_touch_ticks)" = 0 ] && [ "$(val "$1" ctrl_fault)" = none ]
}
adjustments() { sed -n 's/^walksim: step adjustments \([0-9]*\).*/\1/p' "$1"; }

# 1. the push, without and with the adjustment
for i in 1 2 3 4 5 6; do echo "0.15 0 0"; done >"$dir/walk6.steps"
printf 'seed 1\npush step=3 phase=ds impulse=12 dir=180\n' >"$dir/push.world"
for m in no-step-adjust step-adjust; do
  "$W" --inproc --steps "$dir/walk6.steps" --world "$dir/push.world" --"$m" \
    --results "$dir/$m.json" >"$dir/$m.out" 2>"$dir/$m.err"
done
n=$(adjustments "$dir/step-adjust.err")
if ! survived "$dir/no-step-adjust.json" && survived "$dir/step-adjust.json" && [ "${n:-0}" -ge 1 ]; then
  pass "sil-stepadj: 12 N s backward in double support: fell without the adjustment, walked on with it ($n re-plans)"
else
  fail "sil-stepadj: 12 N s backward in double support" \
    "fell without '$(val "$dir/no-step-adjust.json" fell)' (want 1), with '$(val "$dir/step-adjust.json" fell)' (want 0), touches '$(val "$dir/step-adjust.json" body_touch_ticks)', re-plans '$n' (want >= 1)"
fi

# 2. the default walks with it on: no adjustment, the same walk
for s in straight circle; do
  "$W" --inproc --scenario "$s" --step-adjust --results "$dir/$s.json" >"$dir/$s.out" 2>"$dir/$s.err"
  rc=$?
  n=$(adjustments "$dir/$s.err")
  d=$(val "$dir/$s.json" closure_m); y=$(val "$dir/$s.json" closure_yaw_rad)
  [ "$s" = straight ] && { d=0; y=0; }
  if [ $rc -eq 0 ] && survived "$dir/$s.json" && [ "$n" = 0 ] && awk -v d="$d" -v y="$y" 'BEGIN {
       exit !(d <= 0.05 && y <= 2 * 3.14159265 / 180 && y >= -2 * 3.14159265 / 180) }'; then
    pass "sil-stepadj: $s with the adjustment on: no re-plan, no fall (closure $d m, $y rad)"
  else
    fail "sil-stepadj: $s with the adjustment on" "exit $rc, re-plans '$n' (want 0), fell '$(val "$dir/$s.json" fell)', closure '$d' m '$y' rad"
  fi
done
