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
#  4. the estimate acts on the walk only through the torso feedback's orientation (the
#     estimator's filtered one; with --no-est the IMU's frames as they come, which the perfect
#     simulated IMU makes nearly the same): with --no-est the walk lasts as many ticks, does not
#     fall, and ends within 1 mm (final x, y), with the COM RMS and the closure within 1 mm
#     (measured: 0.1 mm), and no estimate error is reported;
#  5. the estimate's error on LCM: the straight walk's ground truth (STRIDE_SIM_TRUTH, every
#     tick) written to an LCM log in process (--lcm file://...?mode=w: no network) and read back
#     by log2csv: as many messages carry a compared estimate (est_valid) as the results count,
#     each estimate is of the instant of the message before (est_t_s, one tick back) and its
#     error is its distance from that message's true COM and velocity (recomputed here), and
#     their RMS is the results' est_com_rms_m / est_vel_rms_mps. About 1 s.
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
  b=$(cat "$dir/$s-off.out")
  ok=1
  for k in ticks fell; do
    [ -n "$(val "$dir/$s.json" $k)" ] && [ "$(val "$dir/$s.json" $k)" = "$(val "$dir/$s-off.json" $k)" ] || ok=0
  done
  for k in final_x_m final_y_m com_rms_m closure_m; do
    awk -v a="$(val "$dir/$s.json" $k)" -v b="$(val "$dir/$s-off.json" $k)" \
      'BEGIN { d = a - b; if (d < 0) d = -d; exit !(a != "" && b != "" && d < 0.001) }' || ok=0
  done
  if [ $rc -eq 0 ] && [ $ok = 1 ] && [ -n "$b" ] && ! grep -q 'est COM' "$dir/$s-off.out" &&
     [ "$(val "$dir/$s-off.json" est_samples)" = 0 ]; then
    pass "sil-est: $s: the walk without the estimate within 1 mm of the one with it (${b#*closure })"
  else
    fail "sil-est: $s: with and without the estimate:" "exit $rc; with: '$(tail -n 1 "$dir/$s.out")'; without: '$b'"
  fi
done

printf 'seed 1\nencoder joint=all noise=0.001\n' >"$dir/enc.world"
"$W" --inproc --scenario straight --world "$dir/enc.world" --results "$dir/enc.json" --quiet \
  >"$dir/enc.out" 2>"$dir/enc.err"
rc=$?
[ $rc -eq 0 ] || fail "sil-est: straight with encoder noise:" "exit $rc; $(tail -n 2 "$dir/enc.err" | tr '\n' ' ')"
within "$dir/enc.json" est_com_rms_m 0.0045 "straight, encoder noise 1 mrad: COM RMS error"
within "$dir/enc.json" est_vel_rms_mps 0.06 "straight, encoder noise 1 mrad: COM velocity RMS error"

# 5. the estimate's error on LCM, read back from a log written in process
L=${BUILDDIR:-build}/log2csv
"$W" --inproc --scenario straight --lcm "file://$dir/truth.lcmlog?mode=w" --lcm-every 1 \
  --results "$dir/lcm.json" --quiet >/dev/null 2>"$dir/lcm.err"
rc=$?
"$L" "$dir/truth.lcmlog" --channel STRIDE_SIM_TRUTH >"$dir/truth.csv" 2>"$dir/log2csv.err"
rl=$?
# prints: messages, with an estimate, bad pairs, RMS of est_com_err_m, RMS of est_vel_err_mps
got=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i
    split("t_s com_m_0 com_m_1 com_vel_mps_0 com_vel_mps_1 est_valid est_t_s com_est_m_0 com_est_m_1 com_vel_est_mps_0 com_vel_est_mps_1 est_com_err_m est_vel_err_mps", need, " ")
    for (k in need) if (!(need[k] in c)) { print "no column " need[k]; exit 1 }
    next }
  { n++
    if ($c["est_valid"] == 1) {
      v++
      e = sqrt(($c["com_est_m_0"] - px)^2 + ($c["com_est_m_1"] - py)^2)
      ev = sqrt(($c["com_vel_est_mps_0"] - pvx)^2 + ($c["com_vel_est_mps_1"] - pvy)^2)
      d = $c["est_t_s"] - pt; if (d < 0) d = -d
      de = e - $c["est_com_err_m"]; if (de < 0) de = -de
      dv = ev - $c["est_vel_err_mps"]; if (dv < 0) dv = -dv
      if (n == 1 || d > 1e-9 || de > 1e-9 || dv > 1e-9) bad++
      s2 += $c["est_com_err_m"]^2; sv2 += $c["est_vel_err_mps"]^2
    }
    pt = $c["t_s"]; px = $c["com_m_0"]; py = $c["com_m_1"]; pvx = $c["com_vel_mps_0"]; pvy = $c["com_vel_mps_1"] }
  END { if (v == 0) { print n + 0, 0, 0, -1, -1; exit }
        printf "%d %d %d %.9f %.9f\n", n, v, bad + 0, sqrt(s2 / v), sqrt(sv2 / v) }' "$dir/truth.csv")
set -- $got
want_n=$(val "$dir/lcm.json" est_samples)
want_r=$(val "$dir/lcm.json" est_com_rms_m)
want_v=$(val "$dir/lcm.json" est_vel_rms_mps)
if [ $rc -eq 0 ] && [ $rl -eq 0 ] && [ $# -eq 5 ] && [ "$2" = "$want_n" ] && [ "$3" = 0 ] &&
   awk -v a="$4" -v b="$want_r" -v c="$5" -v d="$want_v" 'BEGIN { x = a - b; y = c - d
     exit !(b > 0 && x < 1e-6 && -x < 1e-6 && y < 1e-6 && -y < 1e-6) }'; then
  pass "sil-est: the estimate's error on LCM: $2 of $1 ground-truth messages carry it, each paired with the truth one tick back; RMS $4 m, $5 m/s (results $want_r, $want_v)"
else
  fail "sil-est: the estimate's error on LCM:" "exit $rc / log2csv $rl; messages, with an estimate, bad pairs, RMS m, m/s: '$got'; results: $want_n samples, $want_r m, $want_v m/s; $(tail -n 1 "$dir/lcm.err")"
fi
