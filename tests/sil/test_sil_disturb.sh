#!/usr/bin/env bash
# tests/sil/test_sil_disturb.sh — pushes and sensor noise on the simulated robot walking the
# straight scenario in process (walksim --inproc --world FILE; world file lines in
# sil/sim/sim_worldfile.h, their model in sil/sim/sim_push.h and sil/sim/sim_sensor.h).
#  1. a 10 N s forward push (100 N for 0.1 s on the torso) at mid single support of step 4
#     (t = 5.3 s, right foot down) is walked through (the controller survives about 11 N s
#     there), and the results and the trajectory record it: the JSON's push line (phase ss,
#     step 4, start 5.3 s, 10 N s, forward), the CSV's push force summing to 10 N s;
#  2. a 40 N s sideways push at the same instant is a fall the metrics report: the torso tilts
#     past the table's limit (20 deg), the controller latches damping within a second, "fell";
#  3. the same world file and seed twice: identical results JSON (but for the wall-clock keys)
#     and trajectory, byte for byte; another seed: another trajectory;
#  4. typical sensor noise walked through (the straight scenario's own acceptance: COM within
#     3 cm RMS of the pattern, no fall): encoders 0.001 rad sd on every joint; a MEMS IMU of the
#     usual grade: orientation 0.5 deg sd (0.0087 rad) per axis, rate noise 0.01 rad/s, rate
#     bias 0.005 rad/s (0.3 deg/s) with a 0.0005 rad/s/sqrt(s) random walk, one tick of latency;
#  5. the IMU's frame period: 25 ticks (the controller's imu_stale_ticks) still walks, 26 ticks
#     latches imu-stale damping;
#  6. a push at a step the scenario does not walk is refused (status 2, the push named, nothing
#     run).
set -u
cd "$(dirname "$0")/../.." || exit 1
W=${BUILDDIR:-build}/walksim
pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; }
[ -x "$W" ] || { fail "sil-disturb: $W is not built"; exit 0; }
dir=$(mktemp -d /tmp/stride-sil-disturb.XXXXXX)
trap 'rm -rf "$dir"' EXIT
. tests/sil/json_get.sh
val() { json_get "$1" "$2"; }
# survived RESULTS.json: prints nothing and exits 0, or prints what is wrong
survived() {
  awk -v f="$(val "$1" fell)" -v n="$(val "$1" nan_count)" -v c="$(val "$1" foot_collisions)" \
      -v e="$(val "$1" all_exited)" -v we="$(val "$1" walk_end_t_s)" -v tr="$(val "$1" t_rest_s)" \
      -v dt="$(val "$1" damping_t_s)" 'BEGIN {
    if (f != 0 || n != 0 || c != 0 || e != 1 || !(we >= 0 && dt >= we + tr - 0.01)) {
      printf "fell %s, NaN %s, foot collisions %s, all exited %s, walk at rest %s s, damping %s s", f, n, c, e, we, dt; exit 1 } }'
}
run() { # NAME WORLD-TEXT [walksim options]: $dir/NAME.{world,json,csv,out,err}
  local name=$1 text=$2; shift 2
  printf '%s\n' "$text" >"$dir/$name.world"
  "$W" --inproc --scenario straight --world "$dir/$name.world" --results "$dir/$name.json" \
    --traj "$dir/$name.csv" "$@" >"$dir/$name.out" 2>"$dir/$name.err"
}
summary() { sed 's/.*closure/closure/' "$dir/$1.out"; }

# 1. forward 10 N s
run fwd 'push step=4 phase=ss at=0.5 impulse=10 duration=0.1' --traj-every 1
h=$(survived "$dir/fwd.json")
if [ -z "$h" ]; then pass "sil-disturb: 10 N s forward at mid single support of step 4 walked through ($(summary fwd))"
else fail "sil-disturb: 10 N s forward push" "$h; wanted no fall and damping only at the end"; fi
# the results' one push, each value as the file writes it
pv() { json_get "$dir/fwd.json" "pushes.0.$1"; }
pwrong=""
for kv in body=torso 'when=step 4 ss at 0.500' frame=body started=1 t_want_s=5.300000000 start_t_s=5.300000 \
          duration_s=0.100000 force_abs_N=100.000000 impulse_Ns=10.000000 phase=ss step=4 phase_at=0.5000; do
  [ "$(pv "${kv%%=*}")" = "${kv#*=}" ] || pwrong="$pwrong ${kv%%=*}='$(pv "${kv%%=*}")'"
done
if [ "$(json_get "$dir/fwd.json" 'pushes.*.body' | wc -l)" = 1 ] && [ -z "$pwrong" ] &&
   awk -v x="$(pv force_N.0)" -v y="$(pv force_N.1)" -v z="$(pv force_N.2)" \
     'BEGIN { exit !(x > 99.9 && y < 5 && y > -5 && z == 0) }'; then
  pass "sil-disturb: the results record the push (start $(pv start_t_s) s, force $(pv force_N) N, $(pv impulse_Ns) N s, $(pv phase) of step $(pv step))"
else
  fail "sil-disturb: the push in the results" "$(json_get "$dir/fwd.json" 'pushes.*.body' | wc -l) pushes, wrong:${pwrong:- none}, force $(pv force_N); wanted one, step 4 ss at 5.3 s, 10 N s, forward"
fi
csv=$(awk -F, 'NR == 1 { ok = ($26 == "push_fx_N" && $29 == "push_Ns") } NR > 1 && NF == 29 { jx += $26 * 0.001; jy += $27 * 0.001
    if ($29 > 0 && !t0) t0 = $1 } END { if (!ok) print "bad header"; else printf "%.4f %.4f %.3f", jx, jy, t0 }' "$dir/fwd.csv")
if awk -v s="$csv" 'BEGIN { split(s, a, " "); exit !(a[1] > 9.99 && a[1] < 10.01 && a[2] > -0.5 && a[2] < 0.5 && a[3] == 5.301) }'; then
  pass "sil-disturb: the trajectory's push columns sum to $csv (N s x, y; first row t s) (10 N s forward from the tick at 5.300 s)"
else
  fail "sil-disturb: the trajectory's push columns" "'$csv' (impulse x, y, first row), wanted 10 N s forward, first at 5.301 s"
fi

# 2. sideways 40 N s: a fall
run side 'push step=4 phase=ss impulse=40 dir=90'
r=$(awk -v f="$(val "$dir/side.json" fell)" -v t="$(val "$dir/side.json" tilt_max_rad)" \
        -v dt="$(val "$dir/side.json" damping_t_s)" -v we="$(val "$dir/side.json" walk_end_t_s)" 'BEGIN {
    printf "fell %s, tilt %.1f deg, damping %s s, walk at rest %s s", f, t * 57.29578, dt, we
    exit !(f == 1 && t > 15 * 3.14159265 / 180 && dt > 5.3 && dt < 6.3 && (we < 0 || dt < we)) }')
if [ $? -eq 0 ] && grep -q 'fault tilt' "$dir/side.err"; then
  pass "sil-disturb: 40 N s sideways is a fall the metrics report ($r; $(grep -o 'fault [a-z-]*' "$dir/side.err"))"
else
  fail "sil-disturb: 40 N s sideways" "$r; '$(grep -o 'fault [a-z-]*' "$dir/side.err")', wanted fell 1, tilt > 15 deg, tilt damping between 5.3 and 6.3 s"
fi

# 3 and 4. typical noise, twice with the same seed, once with another
noise='encoder joint=all noise=0.001
imu noise=0.0087 rate_noise=0.01 bias=0.005 drift=0.0005 latency=1'
run n1 "seed 3
$noise"
run n2 "seed 3
$noise"
run n3 "seed 4
$noise"
strip() { json_without "$1" 'wall_s|realtime_factor|ode_wall_s|ode_share|world'; }
if [ -s "$dir/n1.csv" ] && cmp -s "$dir/n1.csv" "$dir/n2.csv" && cmp -s <(strip "$dir/n1.json") <(strip "$dir/n2.json") &&
   [ "$(strip "$dir/n1.json" | wc -l)" -gt 60 ]; then
  pass "sil-disturb: the same world file and seed twice: results and trajectory identical ($(wc -l <"$dir/n1.csv") rows)"
else
  fail "sil-disturb: same seed twice" "$(cmp "$dir/n1.csv" "$dir/n2.csv" 2>&1 | head -n 1); $(diff <(strip "$dir/n1.json") <(strip "$dir/n2.json") | head -n 2 | tr '\n' ' ')"
fi
if [ -s "$dir/n3.csv" ] && ! cmp -s "$dir/n1.csv" "$dir/n3.csv"; then
  pass "sil-disturb: another seed, another trajectory (first difference: $(cmp "$dir/n1.csv" "$dir/n3.csv" | sed 's/.*, //'))"
else
  fail "sil-disturb: another seed" "the trajectory is the same"
fi
h=$(survived "$dir/n1.json")
rms=$(val "$dir/n1.json" com_rms_m)
if [ -z "$h" ] && awk -v r="$rms" 'BEGIN { exit !(r < 0.03) }'; then
  pass "sil-disturb: typical sensor noise walked through: COM rms $rms m (< 0.03), tilt max $(val "$dir/n1.json" tilt_max_rad) rad ($(summary n1))"
else
  fail "sil-disturb: typical sensor noise" "${h:-no fall}, COM rms $rms m, wanted < 0.03 m"
fi

# 5. the IMU's period against the controller's freshness check
run p25 'imu period=25'
run p26 'imu period=26'
h=$(survived "$dir/p25.json")
if [ -z "$h" ] && grep -q 'fault none' "$dir/p25.err" && grep -q 'fault imu-stale' "$dir/p26.err"; then
  pass "sil-disturb: IMU every 25 ticks walks ($(summary p25 | sed 's/ *min foot.*//')), every 26 latches imu-stale at $(val "$dir/p26.json" damping_t_s) s"
else
  fail "sil-disturb: IMU period" "25: ${h:-survived}, $(grep -o 'fault [a-z-]*' "$dir/p25.err"); 26: $(grep -o 'fault [a-z-]*' "$dir/p26.err"), wanted none / imu-stale"
fi

# 6. a phase the pattern does not have
printf 'push t=4 impulse=1\npush step=13 phase=ss impulse=1\n' >"$dir/bad.world"
"$W" --inproc --scenario straight --world "$dir/bad.world" --results "$dir/bad.json" >"$dir/bad.out" 2>"$dir/bad.err"
rc=$?
if [ $rc -eq 2 ] && grep -q 'push 2 (step 13 ss) is not in scenario straight' "$dir/bad.err" && [ ! -e "$dir/bad.json" ] &&
   [ ! -s "$dir/bad.out" ]; then
  pass "sil-disturb: a push at step 13 of 11 refused ($(head -n 1 "$dir/bad.err"))"
else
  fail "sil-disturb: push at a step not walked" "exit $rc, '$(head -n 1 "$dir/bad.err")'"
fi
