#!/usr/bin/env bash
# Commands end to end through walkctl: walkctl --loopback --commands (in-process stand-in drives,
# its own clock) inside a private network namespace, commands sent over LCM by build/lcmpub
# --commands, everything recorded by lcm-logger and read back with build/log2csv.
#  1. a scripted sequence: good steps, NaN, out of the envelope, replay, stale, velocity,
#     unknown kind, bad count: each answered on STRIDE_CMD_STATUS with the expected reason;
#  2. a flood of 20 good commands at once: the rate limit (5 burst, 20/s) refuses some;
#  3. 1000 hostile commands (NaN/inf/huge numbers, bad kinds and counts, stale sequence numbers):
#     every one refused and answered, none reaches the controller;
#  4. stop: the walk ends, walkctl finishes normally; its counters agree with what was sent;
#  5. a second run: emergency damping latches damping (fault "requested", exit status 3).
set -u
cd "$(dirname "$0")/../.."
. tests/sil/json_get.sh
B=${BUILDDIR:-build}
URL='udpm://239.255.76.67:7667?ttl=0'
tmp=$(mktemp -d)
ns=stride-cmd-$$
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; wait "$p" 2>/dev/null; done
  ip netns del "$ns" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
pass() { echo "PASS: lcm commands: $1"; }
fail() { echo "FAIL: lcm commands: $1: $2"; }
for f in "$B/walkctl" "$B/lcmpub" "$B/log2csv"; do
  [ -x "$f" ] || { echo "FAIL: lcm commands: $f is missing (make all first)"; exit 1; }
done
[ "$(id -u)" = 0 ] || { echo "FAIL: lcm commands: needs root for ip netns"; exit 1; }
ip netns add "$ns" && ip netns exec "$ns" ip link set lo up &&
  ip netns exec "$ns" ip route add 224.0.0.0/4 dev lo ||
  { echo "FAIL: lcm commands: cannot set up the network namespace"; exit 1; }
inns() { ip netns exec "$ns" "$@"; }

# ---- run 1 -----------------------------------------------------------------------------------
# only the command traffic: the 1 kHz telemetry would crowd the logger's socket on a busy machine
ip netns exec "$ns" lcm-logger --quiet -c 'STRIDE_CMD.*|STRIDE_EVENT' --lcm-url="$URL&recv_buf_size=4194304" \
  "$tmp/run1.lcmlog" >/dev/null 2>&1 &
logger=$!; pids+=($logger)
sleep 0.5
ip netns exec "$ns" "$B/walkctl" --loopback --scenario straight --commands --lcm "$URL" --prio 0 \
  --results "$tmp/ctl1.json" >"$tmp/ctl1.out" 2>&1 &
ctl=$!; pids+=($ctl)
sleep 4 # the walk starts at t = 3 s

cat >"$tmp/seq.txt" <<'CMDS'
# seq kind n  length lateral turn  vx vy yaw
1 1 2  0.2 0 0   0 0 0      # accepted
2 1 2  nan 0 0   0 0 0      # a number is NaN
2 1 2  5.0 0 0   0 0 0      # outside the gait limits
1 3 0  0 0 0     0 0 0      # replay of 1
0 3 0  0 0 0     0 0 0      # stale
3 2 2  0 0 0     0.3 0 0    # velocity, accepted
9 7 0  0 0 0     0 0 0      # unknown kind
9 1 0  0.1 0 0   0 0 0      # no steps
CMDS
want_codes="0 4 5 7 8 0 2 3"
for i in $(seq 10 29); do echo "$i 1 1 0.1 0 0 0 0 0"; done >"$tmp/flood.txt"
awk 'BEGIN { srand(7); for (i = 0; i < 1000; i++) { s = 100000 + i; r = int(rand() * 6)
  if (r == 0) print s, 1, 2, "nan", 0, 0, 0, 0, 0
  else if (r == 1) print s, 2, 3, 0, 0, 0, (rand() < 0.5 ? "inf" : "-inf"), 0, 0
  else if (r == 2) print s, 1, 1, 0, 1e300, 0, 0, 0, 0
  else if (r == 3) print s, int(rand() * 100) + 5, 1, 0.1, 0, 0, 0, 0, 0
  else if (r == 4) print s, 1, (rand() < 0.5 ? 0 : 9), 0.1, 0, 0, 0, 0, 0
  else print 4 + int(rand() * 5), 1, 1, 0.1, 0, 0, 0, 0, 0 } }' >"$tmp/hostile.txt"  # stale: 4..8
echo "200000 3 0 0 0 0 0 0 0" >"$tmp/stop.txt"
inns "$B/lcmpub" --url "$URL" --commands "$tmp/seq.txt" --gap-ms 50 >/dev/null || fail "sending" "sequence"
inns "$B/lcmpub" --url "$URL" --commands "$tmp/flood.txt" --gap-ms 1 >/dev/null || fail "sending" "flood"
sleep 0.5 # the bucket refills (and is refused nothing below)
inns "$B/lcmpub" --url "$URL" --commands "$tmp/hostile.txt" --gap-ms 2 >/dev/null || fail "sending" "hostile"
sleep 0.5
inns "$B/lcmpub" --url "$URL" --commands "$tmp/stop.txt" >/dev/null || fail "sending" "stop"
for _ in $(seq 600); do kill -0 $ctl 2>/dev/null || break; sleep 0.1; done
if kill -0 $ctl 2>/dev/null; then
  fail "stop ends the walk" "walkctl still running 60 s after the stop command"
  kill -INT $ctl
fi
wait $ctl; rc=$?
sleep 0.5; kill -INT $logger; wait $logger 2>/dev/null; pids=()

"$B/log2csv" "$tmp/run1.lcmlog" --out "$tmp/csv1" 2>"$tmp/l2c.err" || fail "log2csv of the run" "$(cat "$tmp/l2c.err")"
st=$tmp/csv1/STRIDE_CMD_STATUS.csv
col() { awk -F, -v name="$2" 'NR == 1 { for (k = 1; k <= NF; k++) if ($k == name) c = k; next } { print $c }' "$1"; }
n_status=$(($(wc -l <"$st" 2>/dev/null || echo 1) - 1))

# statuses by sequence number: seq,reason_code,accepted,n_accepted,n_rejected
rows=$(paste -d, <(col "$st" seq) <(col "$st" reason_code) <(col "$st" accepted) \
                 <(col "$st" n_accepted) <(col "$st" n_rejected))
# 1. the scripted sequence (seq 0..3 and 9), answered in order with the right reasons
want="1:0 2:4 2:5 1:7 0:8 3:0 9:2 9:3"
got=$(echo "$rows" | awk -F, '$1 <= 3 || $1 == 9 { printf "%s%s:%s", n++ ? " " : "", $1, $2 }')
[ "$got" = "$want" ] && pass "each command answered with its reason ($got)" \
  || fail "each command answered with its reason" "seq:reason '$got', want '$want'"

# 2. the flood (seq 10..29): some accepted, then the rate limit (code 9)
n_ok=$(echo "$rows" | awk -F, '$1 >= 10 && $1 <= 29 && $2 == 0' | wc -l)
n_rate=$(echo "$rows" | awk -F, '$1 >= 10 && $1 <= 29 && $2 == 9' | wc -l)
n_fl=$(echo "$rows" | awk -F, '$1 >= 10 && $1 <= 29' | wc -l)
[ "$n_rate" -ge 1 ] && [ "$n_ok" -ge 1 ] && [ $((n_rate + n_ok)) -eq "$n_fl" ] \
  && pass "a flood of 20 is rate limited ($n_ok accepted, $n_rate refused of $n_fl logged)" \
  || fail "a flood of 20 is rate limited" "$n_ok accepted, $n_rate rate-limited of $n_fl logged"

# 3. the hostile thousand (seq 4..8 stale, 100000.. malformed): UDP may lose a few on a busy
#    machine (walkctl counts what arrived); of those that arrived none was accepted: every
#    answer says refused, and the cumulative accepted count does not move from the first
#    hostile answer to the stop (which adds exactly one)
hrows=$(echo "$rows" | awk -F, '($1 >= 4 && $1 <= 8) || ($1 >= 100000 && $1 < 200000)')
n_h=$(echo "$hrows" | grep -c .)
n_h_ok=$(echo "$hrows" | awk -F, '$3 == 1' | wc -l)
acc0=$(echo "$hrows" | head -1 | cut -d, -f4)
n_moved=$(echo "$hrows" | awk -F, -v a="$acc0" '$4 != a' | wc -l)
stop_row=$(echo "$rows" | awk -F, '$1 == 200000')
stop_acc=$(echo "$stop_row" | cut -d, -f4)
if [ "$n_h" -ge 900 ] && [ "$n_h_ok" -eq 0 ] && [ "$n_moved" -eq 0 ] && [ "${stop_acc:-0}" -eq $((acc0 + 1)) ]; then
  pass "1000 hostile commands refused ($n_h answers logged, 0 accepted, accepted count held at $acc0)"
else
  fail "1000 hostile commands refused" "$n_h answers logged, $n_h_ok accepted, $n_moved moved the count, stop at ${stop_acc:-none} vs $acc0"
fi

# 4. the stop: accepted and applied; walkctl done; its exact counters add up:
#    accepted = 1 + 1 (velocity) + the flood's accepted + the stop; received = accepted + refused
sum=$(grep -E '^walkctl: commands:' "$tmp/ctl1.out")
acc_want=$((2 + n_ok + 1))
recv=$(echo "$sum" | sed -nE 's/.*: ([0-9]+) received.*/\1/p')
if [ $rc -eq 0 ] && grep -q 'ended in done' "$tmp/ctl1.out" && [ "${recv:-0}" -ge 930 ] && [ "$recv" -le 1029 ] &&
   [ "$stop_row" = "200000,0,1,$acc_want,$((recv - acc_want))" ] &&
   echo "$sum" | grep -q "$recv received, $acc_want accepted, $((recv - acc_want)) rejected, $acc_want applied"; then
  pass "stop ends the walk; $recv of 1029 received, $acc_want accepted and applied, $((recv - acc_want)) refused"
else
  fail "stop ends the walk" "rc $rc, stop status '$stop_row', '$sum' (want $acc_want accepted); $(grep 'ended in' "$tmp/ctl1.out")"
fi
ev=$tmp/csv1/STRIDE_EVENT.csv
n_applied=$(grep -c 'applied"' "$ev" 2>/dev/null)
[ "$n_applied" -ge 3 ] && grep -q '"stop applied"' "$ev" \
  && pass "accepted commands reached the controller ($n_applied applied events, stop among them)" \
  || fail "accepted commands reached the controller" "$n_applied applied events"

# ---- run 2: emergency damping ------------------------------------------------------------
ip netns exec "$ns" "$B/walkctl" --loopback --scenario straight --commands --lcm "$URL" --prio 0 \
  --results "$tmp/ctl2.json" >"$tmp/ctl2.out" 2>&1 &
ctl=$!; pids+=($ctl)
sleep 4
echo "1 4 0 0 0 0 0 0 0" >"$tmp/damp.txt"
inns "$B/lcmpub" --url "$URL" --commands "$tmp/damp.txt" >/dev/null
for _ in $(seq 300); do kill -0 $ctl 2>/dev/null || break; sleep 0.1; done
kill -0 $ctl 2>/dev/null && kill -INT $ctl
wait $ctl; rc=$?; pids=()
if [ $rc -eq 3 ] && [ "$(json_get "$tmp/ctl2.json" fault)" = requested ] &&
   grep -q 'damping requested by an operator command' "$tmp/ctl2.out"; then
  pass "emergency damping latches damping (exit 3, fault requested)"
else
  fail "emergency damping latches damping" "rc $rc; $(grep 'ended in' "$tmp/ctl2.out")"
fi
