#!/usr/bin/env bash
# tests/sil/test_sil_est.sh — the controller's state estimate (est.h) against the simulator's
# ground truth, in process (walksim --inproc: the same controller tick and ODE robot in one
# process, seconds per walk), on the straight walk and the paper's circle:
#  1. the estimated COM's horizontal RMS error over the walk below 3 mm, its worst below 6 mm
#     (measured: 0.19 / 0.45 mm straight, 0.8 / 1.5 mm circle; the leg odometry drifts a
#     fraction of a millimetre per step as the feet rock on the ground, and choices of the
#     hand-over moment gave up to 1.7 mm RMS on the circle; 3 mm is a fifth of the controller's
#     own COM tracking error and 1/70 of the foot's length);
#  2. the estimated COM velocity's RMS error below 25 mm/s, its worst below 0.15 m/s (measured:
#     6.7 and 27 mm/s straight, 9 and 34 mm/s circle, at the touchdowns' impacts; the raw
#     odometry differentiated tick by tick is off by 140 and 210 mm/s RMS; 25 mm/s moves the
#     capture point by 6 mm);
#  3. straight with encoder noise of the usual grade (world file `encoder joint=all
#     noise=0.001`, seed 1): COM RMS error below 4.5 mm and velocity RMS error below 60 mm/s
#     (measured 2.8 mm and 28 mm/s, seeds 1..4 2.0 to 4.1 mm: each hand-over carries the mean of
#     the next sole's noisy readings over a double support, the filter smooths the rest; taking
#     one tick's reading instead gave 5.2 mm);
#  4. the estimate does not act on the walk: with --no-est every walk number is the same
#     (the summary without its estimate part and every result but the estimate's and the wall
#     clock's, byte for byte) and no estimate error is reported.
set -u
cd "$(dirname "$0")/../.." || exit 1
W=${BUILDDIR:-build}/walksim
pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; }
[ -x "$W" ] || { fail "sil-est: $W is not built"; exit 0; }
dir=$(mktemp -d /tmp/stride-sil-est.XXXXXX)
trap 'rm -rf "$dir"' EXIT
. tests/sil/json_get.sh
val() { json_get "$1" "$2"; }
# within FILE KEY BOUND WHAT: the value of KEY is >= 0 and below BOUND
within() {
  local v
  v=$(val "$1" "$2")
  if [ -n "$v" ] && awk -v v="$v" -v b="$3" 'BEGIN { exit !(v >= 0 && v < b) }'; then
    pass "sil-est: $4 ($2 = $v, bound $3)"
  else
    fail "sil-est: $4: $2 = '${v:-missing}', wanted 0 <= v < $3"
  fi
}

for s in straight circle; do
  "$W" --inproc --scenario $s --results "$dir/$s.json" --quiet >"$dir/$s.out" 2>"$dir/$s.err"
  rc=$?
  n=$(val "$dir/$s.json" est_samples)
  if [ $rc -eq 0 ] && [ -n "$n" ] && [ "$n" -gt 1000 ]; then
    pass "sil-est: $s walked in process, $n estimate samples over the walk"
  else
    fail "sil-est: $s:" "exit $rc, est_samples '${n:-missing}' (want > 1000); $(tail -n 2 "$dir/$s.err" | tr '\n' ' ')"
  fi
  within "$dir/$s.json" est_com_rms_m 0.003 "$s: COM RMS error"
  within "$dir/$s.json" est_com_max_m 0.006 "$s: COM worst error"
  within "$dir/$s.json" est_vel_rms_mps 0.025 "$s: COM velocity RMS error"
  within "$dir/$s.json" est_vel_max_mps 0.15 "$s: COM velocity worst error"

  "$W" --inproc --no-est --scenario $s --results "$dir/$s-off.json" --quiet >"$dir/$s-off.out" 2>&1
  rc=$?
  a=$(sed -E 's/est COM rms [0-9.]+ max [0-9.]+ m vel rms [0-9.]+ max [0-9.]+ m\/s  //' "$dir/$s.out")
  b=$(cat "$dir/$s-off.out")
  # every result but the estimate's and the wall-clock ones, at the results' 6 decimals
  skip='est_[a-z_]+|wall_s|realtime_factor|ode_wall_s|ode_share'
  ja=$(json_without "$dir/$s.json" "$skip")
  jb=$(json_without "$dir/$s-off.json" "$skip" 2>/dev/null)
  if [ $rc -eq 0 ] && [ -n "$b" ] && [ "$a" = "$b" ] && ! grep -q 'est COM' "$dir/$s-off.out" &&
     [ -n "$jb" ] && [ "$ja" = "$jb" ] && [ "$(val "$dir/$s-off.json" est_samples)" = 0 ]; then
    pass "sil-est: $s: the same walk without the estimate (${b#*closure })"
  else
    fail "sil-est: $s: with and without the estimate:" "exit $rc; with: '$a'; without: '$b'"
  fi
done

printf 'seed 1\nencoder joint=all noise=0.001\n' >"$dir/enc.world"
"$W" --inproc --scenario straight --world "$dir/enc.world" --results "$dir/enc.json" --quiet \
  >"$dir/enc.out" 2>"$dir/enc.err"
rc=$?
[ $rc -eq 0 ] || fail "sil-est: straight with encoder noise:" "exit $rc; $(tail -n 2 "$dir/enc.err" | tr '\n' ' ')"
within "$dir/enc.json" est_com_rms_m 0.0045 "straight, encoder noise 1 mrad: COM RMS error"
within "$dir/enc.json" est_vel_rms_mps 0.06 "straight, encoder noise 1 mrad: COM velocity RMS error"
