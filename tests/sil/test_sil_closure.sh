#!/usr/bin/env bash
# tests/sil/test_sil_closure.sh — the paper's circle in process (walksim --inproc --scenario
# circle, about 1 s), measured from the walk's start and against what the controller commands:
#  1. the pelvis at the end within 2 cm and 2 deg of where it stood when the walk started
#     (walk_closure_m, walk_closure_yaw_rad; measured 3.8 mm and 0.59 deg). The results'
#     closure_m (3.4 cm) counts from where the simulator starts the pelvis, before the stand
#     ramp sets the walking posture with the pelvis 3 cm behind the COM;
#  2. the true COM within 1 cm RMS, horizontally, of the COM the controller commands (the
#     pattern's plus the legs' compensation offset, cmd_com_rms_xy_m; measured 0.91 cm). The
#     results' com_rms_m (1.54 cm) is against the pattern alone, and the compensation moves the
#     COM off it on purpose (the offset's own RMS is 1.07 cm on the circle).
set -u
cd "$(dirname "$0")/../.." || exit 1
W=${BUILDDIR:-build}/walksim
pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; }
[ -x "$W" ] || { fail "sil-closure: $W is not built"; exit 0; }
dir=$(mktemp -d /tmp/stride-sil-closure.XXXXXX)
trap 'rm -rf "$dir"' EXIT
. tests/sil/json_get.sh
"$W" --inproc --scenario circle --results "$dir/c.json" --quiet >"$dir/c.out" 2>"$dir/c.err"
rc=$?
[ $rc -eq 0 ] || fail "sil-closure: circle in process:" "exit $rc; $(tail -n 2 "$dir/c.err" | tr '\n' ' ')"
# check KEY CONDITION WHAT: CONDITION on v, the value of KEY
check() {
  local v
  v=$(json_get "$dir/c.json" "$1")
  if [ -n "$v" ] && awk -v v="$v" "BEGIN { exit !($2) }"; then
    pass "sil-closure: $3 ($1 = $v)"
  else
    fail "sil-closure: $3:" "$1 = '${v:-missing}', wanted $2"
  fi
}
check walk_closure_m 'v >= 0 && v < 0.02' "circle: back within 2 cm of where the walk started"
check walk_closure_yaw_rad 'v >= 0 && v < 2 * 3.14159265 / 180' "circle: heading within 2 deg of the walk's start"
check cmd_com_samples 'v > 10000' "circle: the commanded COM compared over the walk"
check cmd_com_rms_xy_m 'v >= 0 && v < 0.01' "circle: COM within 1 cm RMS of the commanded COM"
