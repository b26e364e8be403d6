#!/usr/bin/env bash
# log2csv on logs with known values: build/lcmpub writes every stride type with values fixed by
# formulas (sil/lcmpub/lcmpub.c); the checks below recompute those formulas in awk, parse the
# column names from lcmtypes/*.lcm on their own, and feed log2csv truncated, corrupt and foreign
# files. The last part records live traffic with lcm-logger inside a private network namespace
# (as sil/run --lcm-log does) and converts that log.
set -u
cd "$(dirname "$0")/../.."
B=${BUILDDIR:-build}
L2C=$B/log2csv
PUB=$B/lcmpub
tmp=$(mktemp -d)
ns=""
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; wait "$p" 2>/dev/null; done
  [ -n "$ns" ] && ip netns del "$ns" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
pass() { echo "PASS: log2csv: $1"; }
fail() { echo "FAIL: log2csv: $1: $2"; }
for f in "$L2C" "$PUB"; do
  [ -x "$f" ] || { echo "FAIL: log2csv: $f is missing (make all first)"; exit 1; }
done

N=57
"$PUB" --log "$tmp/k.lcmlog" --count $N || { echo "FAIL: log2csv: lcmpub --log failed"; exit 1; }

# 1. one file per channel, header + N rows
t="one CSV per channel with a header row and every message"
if "$L2C" "$tmp/k.lcmlog" --out "$tmp/csv" 2>"$tmp/err"; then
  bad=""
  for ch in STRIDE_JOINTS STRIDE_WALK STRIDE_TIMING STRIDE_CAN STRIDE_EVENT STRIDE_CMD_STATUS \
            STRIDE_SIM_TRUTH STRIDE_CMD; do
    f=$tmp/csv/$ch.csv
    [ -f "$f" ] || { bad="$bad $ch:missing"; continue; }
    n=$(wc -l <"$f"); [ "$n" -eq $((N + 1)) ] || bad="$bad $ch:$n-lines"
  done
  [ -z "$bad" ] && pass "$t" || fail "$t" "$bad"
else
  fail "$t" "exit $?: $(cat "$tmp/err")"
fi

# 2. the header row is log_utime then the .lcm fields in order (parsed here from the .lcm text)
t="headers match the lcmtypes definitions"
lcm_columns() {
  awk '
    /^[ \t]*const/ { next }
    match($0, /^[ \t]*(int8_t|int16_t|int32_t|int64_t|double|float|string|boolean|byte)[ \t]+[A-Za-z_][A-Za-z0-9_]*[ \t]*(\[[ \t]*[0-9]+[ \t]*\])*[ \t]*;/) {
      s = substr($0, RSTART, RLENGTH); sub(/^[ \t]*[a-z0-9_]+[ \t]+/, "", s); sub(/[ \t]*;.*/, "", s)
      name = s; sub(/\[.*/, "", name); gsub(/[ \t]/, "", name)
      n = 0; dims = s
      while (match(dims, /\[[ \t]*[0-9]+[ \t]*\]/)) { d = substr(dims, RSTART + 1, RLENGTH - 2); gsub(/[ \t]/, "", d); dim[++n] = d + 0; dims = substr(dims, RSTART + RLENGTH) }
      if (n == 0) out = out "," name
      else if (n == 1) for (a = 0; a < dim[1]; a++) out = out "," name "_" a
      else for (a = 0; a < dim[1]; a++) for (b = 0; b < dim[2]; b++) out = out "," name "_" a "_" b
    }
    END { print "log_utime" out }' "$1"
}
bad=""
for pair in STRIDE_JOINTS:joint_state STRIDE_WALK:walk_state STRIDE_TIMING:loop_timing \
            STRIDE_CAN:can_stats STRIDE_EVENT:event STRIDE_CMD_STATUS:command_status \
            STRIDE_SIM_TRUTH:sim_truth STRIDE_CMD:command; do
  ch=${pair%%:*}; ty=${pair#*:}
  want=$(lcm_columns "lcmtypes/$ty.lcm")
  got=$(head -1 "$tmp/csv/$ch.csv" 2>/dev/null)
  [ "$want" = "$got" ] || bad="$bad $ch"
done
[ -z "$bad" ] && pass "$t" || fail "$t" "differs for$bad"

# 3. the values: recomputed from the documented formulas, row by row
t="rows carry the known values"
check() { # file, awk program over named columns c["name"]; prints bad rows
  awk -F, -v prog="$2" '
    NR == 1 { for (k = 1; k <= NF; k++) c[$k] = k; next }
    { i = NR - 2 }
    function v(name) { if (!(name in c)) { print "no column " name; exit 1 } return $(c[name]) }
    function near(a, b) { return (a - b < 1e-12 && b - a < 1e-12) }
    '"$2"'
  ' "$1"
}
errs=$(
check "$tmp/csv/STRIDE_JOINTS.csv" '
  { if (v("log_utime") != 1700000000000000 + 10000 * i || v("tick") != i) print "joints row " i " time"
    for (j = 0; j < 12; j++) {
      if (!near(v("q_rad_" j), 0.1 * j + 0.001 * i)) print "joints row " i " q " j
      if (!near(v("q_ref_rad_" j), 0.1 * j + 0.001 * i + 0.01)) print "joints row " i " q_ref " j
      if (v("tau_Nm_" j) != i - j || v("mode_" j) != j % 4 || v("fault_" j) != 2 ^ (j % 4)) print "joints row " i " tau/mode/fault " j
      if (v("age_ticks_" j) != i % 3 || !near(v("qd_rad_s_" j), -0.5 * j)) print "joints row " i " age/qd " j } }'
check "$tmp/csv/STRIDE_WALK.csv" '
  { n = int(i / 10) + 1; if (n > 16) n = 16
    if (v("n_planned") != n || v("support") != i % 3 || v("step_index") != int(i / 10)) print "walk row " i " counts"
    if (!near(v("com_pattern_m_0"), 0.01 * i) || !near(v("com_pattern_m_1"), 0.05 * sin(0.1 * i))) print "walk row " i " com"
    if (!near(v("com_est_m_2"), 0.502)) print "walk row " i " com_est"
    for (k = 0; k < 16; k++) {
      y = (k < n) ? ((k % 2 == 0) ? 0.1 : -0.1) : 0
      if (!near(v("planned_m_" k "_1"), y) || !near(v("planned_m_" k "_0"), (k < n) ? 0.1 * k : 0)) print "walk row " i " planned " k
      if (k < n && !near(v("placed_m_" k "_0"), 0.1 * k + 0.005)) print "walk row " i " placed " k } }'
check "$tmp/csv/STRIDE_EVENT.csv" '
  { if ($(c["text"]) != "\"event " i "\"" || v("code") != i || v("joint") != i % 12 || !near(v("value"), 0.5 * i)) print "event row " i }'
check "$tmp/csv/STRIDE_TIMING.csv" '
  { if (v("latency_ns") != 1000 + i || v("compute_ns") != 20000 + 3 * i || v("latency_hist_31") != 31 + i) print "timing row " i }'
check "$tmp/csv/STRIDE_CAN.csv" '
  { if (v("tx_frames_3") != 1000 * i + 3 || !near(v("load_worst_2"), 0.77) || v("n_buses") != 4) print "can row " i }'
check "$tmp/csv/STRIDE_SIM_TRUTH.csv" '
  { if (!near(v("pelvis_m_0"), 0.01 * i) || v("contact_0") != i % 2 || !near(v("force_N_1_2"), 274.6) || !near(v("q_rad_11"), 1.1 + 0.001 * i)) print "truth row " i }'
check "$tmp/csv/STRIDE_CMD_STATUS.csv" '
  { if (v("seq") != i + 1 || v("accepted") != i % 2 || $(c["reason_text"]) != "\"status " i "\"") print "status row " i }'
)
[ -z "$errs" ] && pass "$t" || fail "$t" "$(echo "$errs" | head -5 | tr '\n' ';')"

# 4. --channel without --out writes that channel to stdout, the same rows
t="--channel to stdout"
if "$L2C" "$tmp/k.lcmlog" --channel STRIDE_CAN >"$tmp/can.csv" 2>/dev/null && cmp -s "$tmp/can.csv" "$tmp/csv/STRIDE_CAN.csv"; then
  pass "$t"
else
  fail "$t" "differs from the per-channel file"
fi

# 5. evil logs: each a clear error and exit 1; rows before the damage are kept
sz=$(stat -c %s "$tmp/k.lcmlog")
head -c $((sz - 11)) "$tmp/k.lcmlog" >"$tmp/trunc.lcmlog"
t="a truncated log is an error"
"$L2C" "$tmp/trunc.lcmlog" --out "$tmp/tr" 2>"$tmp/err"; rc=$?
n=$(($(wc -l <"$tmp/tr/STRIDE_CMD.csv" 2>/dev/null || echo 0)))
if [ $rc -eq 1 ] && grep -q "truncated" "$tmp/err" && [ "$n" -eq $N ]; then
  pass "$t ($(head -1 "$tmp/err"))"
else
  fail "$t" "rc $rc, STRIDE_CMD lines $n (want $N), stderr: $(head -1 "$tmp/err")"
fi
t="bytes between events are an error"
{ head -c 3000 "$tmp/k.lcmlog"; printf 'not an event at all'; tail -c +3001 "$tmp/k.lcmlog"; } >"$tmp/mid.lcmlog"
"$L2C" "$tmp/mid.lcmlog" --out "$tmp/mid" 2>"$tmp/err"; rc=$?
[ $rc -eq 1 ] && grep -qE "corrupt|truncated" "$tmp/err" && pass "$t" || fail "$t" "rc $rc: $(head -1 "$tmp/err")"
t="a file that is not a log is an error"
printf 'timestamp,channel\n1,2\n' >"$tmp/no.lcmlog"; : >"$tmp/empty.lcmlog"
"$L2C" "$tmp/no.lcmlog" 2>"$tmp/err"; rc1=$?
"$L2C" "$tmp/empty.lcmlog" 2>>"$tmp/err"; rc2=$?
"$L2C" "$tmp/does-not-exist.lcmlog" 2>>"$tmp/err"; rc3=$?
[ $rc1 -eq 1 ] && [ $rc2 -eq 1 ] && [ $rc3 -eq 1 ] && [ "$(grep -c 'not an LCM log' "$tmp/err")" -eq 2 ] \
  && pass "$t" || fail "$t" "rc $rc1/$rc2/$rc3: $(tr '\n' ';' <"$tmp/err")"
t="a message that does not decode as its type is an error"
# a well-framed first event whose payload lost its last 8 bytes (the frame's length says so)
python3 - "$tmp/k.lcmlog" "$tmp/short.lcmlog" <<'PY'
import struct, sys
d = open(sys.argv[1], 'rb').read()
magic, num, ts, clen, dlen = struct.unpack('>IqqII', d[:28])
body = d[28:28 + clen + dlen]
out = struct.pack('>IqqII', magic, num, ts, clen, dlen - 8) + body[:clen + dlen - 8]
open(sys.argv[2], 'wb').write(out + d[28 + clen + dlen:])
PY
"$L2C" "$tmp/short.lcmlog" --out "$tmp/short" 2>"$tmp/err"; rc=$?
[ $rc -eq 1 ] && grep -q "does not decode" "$tmp/err" && pass "$t" || fail "$t" "rc $rc: $(head -1 "$tmp/err")"
t="bad command line exits 2"
"$L2C" 2>/dev/null; rc1=$?; "$L2C" "$tmp/k.lcmlog" --bogus 2>/dev/null; rc2=$?
[ $rc1 -eq 2 ] && [ $rc2 -eq 2 ] && pass "$t" || fail "$t" "rc $rc1/$rc2"

# 6. live: lcm-logger records lcmpub inside a private network namespace; log2csv reads it
t="a log recorded live by lcm-logger (netns)"
if [ "$(id -u)" != 0 ] || ! command -v lcm-logger >/dev/null; then
  fail "$t" "needs root (ip netns) and lcm-logger"
else
  ns=stride-l2c-$$
  ip netns add "$ns" && ip netns exec "$ns" ip link set lo up &&
    ip netns exec "$ns" ip route add 224.0.0.0/4 dev lo
  ip netns exec "$ns" lcm-logger --quiet "$tmp/live.lcmlog" >"$tmp/logger.out" 2>&1 &
  pids+=($!)
  sleep 1
  ip netns exec "$ns" "$PUB" --count 40 --rate 100 2>"$tmp/pub.err"; prc=$?
  sleep 0.5
  kill -INT "${pids[0]}"; wait "${pids[0]}" 2>/dev/null; pids=()
  if [ $prc -ne 0 ]; then
    fail "$t" "lcmpub: $(cat "$tmp/pub.err")"
  elif "$L2C" "$tmp/live.lcmlog" --out "$tmp/live" 2>"$tmp/err"; then
    n=$(($(wc -l <"$tmp/live/STRIDE_JOINTS.csv") - 1))
    errs=$(check "$tmp/live/STRIDE_JOINTS.csv" '{ for (j = 0; j < 12; j++) if (!near(v("q_rad_" j), 0.1 * j + 0.001 * i)) print "row " i }')
    [ "$n" -eq 40 ] && [ -z "$errs" ] && pass "$t" || fail "$t" "$n rows (want 40) $errs"
  else
    fail "$t" "$(cat "$tmp/err")"
  fi
fi
