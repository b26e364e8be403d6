#!/usr/bin/env bash
# Commands end to end through walkctl: walkctl --loopback --commands (in-process stand-in drives,
# its own clock) inside a private network namespace, commands sent over LCM by build/lcmpub
# --commands, everything recorded by lcm-logger and read back with build/log2csv. walkctl takes
# only commands signed with a key made here (--key); lcmpub signs with it.
#  0. walkctl refuses to start: --commands without a key, unsigned commands on a ttl=1 URL, a
#     clock skew without a key or beyond 600 s, a key file that group or others may read, a key
#     file of the wrong length;
#  1. a scripted sequence: good steps, NaN, out of the envelope, replay, stale, velocity,
#     unknown kind, bad count: each answered on STRIDE_CMD_STATUS with the expected reason;
#  2. a flood of 20 good commands at once: the rate limit (5 burst, 20/s) refuses some;
#  2a. the MAC check: an unsigned command, one signed with another key, one modified on the way
#     (its sequence number's last byte), and a signed command sent twice: refused as unsigned,
#     another key, bad MAC and replay, each counted with its reason; the first of the pair taken;
#     a signed command dated 10 s before walkctl started (a recording replayed after a restart)
#     and one dated 10 s ahead: refused by their date (13);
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
key=$tmp/robot.key other=$tmp/other.key
for k in "$key" "$other"; do (umask 077; { od -An -tx1 -N32 /dev/urandom | tr -d ' \n'; echo; } >"$k"); done

# ---- 0: start refusals (each exits 2 before a tick) --------------------------------------------
refuse() { # what, wanted text, walkctl options...
  local what=$1 want=$2; shift 2
  out=$("$B/walkctl" --loopback --scenario straight --prio 0 --duration 0.01 "$@" 2>&1); r=$?
  if [ $r -eq 2 ] && echo "$out" | grep -q -- "$want"; then pass "refused to start: $what (exit 2)"
  else fail "refused to start: $what" "exit $r, '$(echo "$out" | tail -1)', want exit 2 and '$want'"; fi
}
refuse "commands without a key" "needs --key FILE" --commands
refuse "unsigned commands on a ttl=1 URL" "can leave the machine" --commands --insecure-commands \
  --lcm 'udpm://239.255.76.67:7667?ttl=1'
refuse "a clock skew without a key" "goes with --key" --commands --insecure-commands --max-clock-skew 5
refuse "a clock skew beyond 600 s" "must be 0..600" --commands --key "$key" --max-clock-skew 601
cp "$key" "$tmp/shared.key"; chmod 640 "$tmp/shared.key"
refuse "a key file group may read" "chmod 600" --commands --key "$tmp/shared.key"
(umask 077; echo 0011 >"$tmp/short.key")
refuse "a key file of 4 hex digits" "want 64 hex digits" --commands --key "$tmp/short.key"

# ---- run 1 -----------------------------------------------------------------------------------
# only the command traffic: the 1 kHz telemetry would crowd the logger's socket on a busy machine
ip netns exec "$ns" lcm-logger --quiet -c 'STRIDE_CMD.*|STRIDE_EVENT' --lcm-url="$URL&recv_buf_size=4194304" \
  "$tmp/run1.lcmlog" >/dev/null 2>&1 &
logger=$!; pids+=($logger)
sleep 0.5
ip netns exec "$ns" "$B/walkctl" --loopback --scenario straight --commands --key "$key" --lcm "$URL" \
  --prio 0 --results "$tmp/ctl1.json" >"$tmp/ctl1.out" 2>&1 &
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
echo "30 1 1 0.1 0 0 0 0 0" >"$tmp/a30.txt"
echo "31 1 1 0.1 0 0 0 0 0" >"$tmp/a31.txt"
echo "32 1 1 0.1 0 0 0 0 0" >"$tmp/a32.txt"   # byte 23 flipped: read as seq 33
printf '34 1 1 0.1 0 0 0 0 0\n34 1 1 0.1 0 0 0 0 0\n' >"$tmp/a34.txt"
echo "35 1 1 0.1 0 0 0 0 0" >"$tmp/a35.txt"
echo "36 1 1 0.1 0 0 0 0 0" >"$tmp/a36.txt"
send() { inns "$B/lcmpub" --url "$URL" "$@" >/dev/null; }
send --commands "$tmp/seq.txt" --key "$key" --gap-ms 50 || fail "sending" "sequence"
send --commands "$tmp/flood.txt" --key "$key" --gap-ms 1 || fail "sending" "flood"
sleep 0.5 # the bucket refills (and is refused nothing below)
send --commands "$tmp/a30.txt" || fail "sending" "unsigned"
send --commands "$tmp/a31.txt" --key "$other" || fail "sending" "another key"
send --commands "$tmp/a32.txt" --key "$key" --flip-byte 23 || fail "sending" "modified"
send --commands "$tmp/a34.txt" --key "$key" --gap-ms 50 || fail "sending" "twice"
send --commands "$tmp/a35.txt" --key "$key" --date-offset -10 || fail "sending" "recorded"
send --commands "$tmp/a36.txt" --key "$key" --date-offset 10 || fail "sending" "ahead"
sleep 0.2
send --commands "$tmp/hostile.txt" --key "$key" --gap-ms 2 || fail "sending" "hostile"
sleep 0.5
send --commands "$tmp/stop.txt" --key "$key" || fail "sending" "stop"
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

# 2a. the MAC check: unsigned (10), another key (11), modified (12, answered with the seq it read),
#     the same signed command twice: taken (0), then a replay (7); dated before the run, ahead (13)
want="30:10:0 31:11:0 33:12:0 34:0:1 34:7:0 35:13:0 36:13:0"
got=$(echo "$rows" | awk -F, '$1 >= 30 && $1 <= 36 { printf "%s%s:%s:%s", n++ ? " " : "", $1, $2, $3 }')
[ "$got" = "$want" ] && pass "the MAC check refuses unsigned, another key, a modified byte, a date outside the run; a replay is refused ($got)" \
  || fail "the MAC check" "seq:reason:accepted '$got', want '$want'"
nbr=$(awk -F, 'NR == 1 { for (k = 1; k <= NF; k++) c[$k] = k; next }
  $c["seq"] == 36 { print $c["n_by_reason_10"], $c["n_by_reason_11"], $c["n_by_reason_12"], $c["n_by_reason_13"] }' "$st")
[ "$nbr" = "1 1 1 2" ] && pass "each MAC refusal counted with its own reason (n_by_reason 10..13: $nbr)" \
  || fail "each MAC refusal counted with its own reason" "n_by_reason 10..13 '$nbr', want '1 1 1 2'"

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
acc_want=$((2 + n_ok + 1 + 1))
recv=$(echo "$sum" | sed -nE 's/.*: ([0-9]+) received.*/\1/p')
if [ $rc -eq 0 ] && grep -q 'ended in done' "$tmp/ctl1.out" && [ "${recv:-0}" -ge 930 ] && [ "$recv" -le 1036 ] &&
   [ "$stop_row" = "200000,0,1,$acc_want,$((recv - acc_want))" ] &&
   echo "$sum" | grep -q "$recv received, $acc_want accepted, $((recv - acc_want)) rejected, $acc_want applied"; then
  pass "stop ends the walk; $recv of 1036 received, $acc_want accepted and applied, $((recv - acc_want)) refused"
else
  fail "stop ends the walk" "rc $rc, stop status '$stop_row', '$sum' (want $acc_want accepted); $(grep 'ended in' "$tmp/ctl1.out")"
fi
grep -q 'MAC check: 1 unsigned, 1 another key, 1 bad MAC, 2 dated outside this run' "$tmp/ctl1.out" \
  && pass "walkctl's summary counts the MAC refusals (1 unsigned, 1 another key, 1 bad MAC, 2 dated outside this run)" \
  || fail "walkctl's summary counts the MAC refusals" "'$(grep 'MAC check' "$tmp/ctl1.out")'"
ev=$tmp/csv1/STRIDE_EVENT.csv
n_applied=$(grep -c 'applied"' "$ev" 2>/dev/null)
[ "$n_applied" -ge 3 ] && grep -q '"stop applied"' "$ev" \
  && pass "accepted commands reached the controller ($n_applied applied events, stop among them)" \
  || fail "accepted commands reached the controller" "$n_applied applied events"

# ---- run 2: emergency damping ------------------------------------------------------------
ip netns exec "$ns" "$B/walkctl" --loopback --scenario straight --commands --key "$key" --lcm "$URL" \
  --prio 0 --results "$tmp/ctl2.json" >"$tmp/ctl2.out" 2>&1 &
ctl=$!; pids+=($ctl)
sleep 4
echo "1 4 0 0 0 0 0 0 0" >"$tmp/damp.txt"
send --commands "$tmp/damp.txt" --key "$key"
for _ in $(seq 300); do kill -0 $ctl 2>/dev/null || break; sleep 0.1; done
kill -0 $ctl 2>/dev/null && kill -INT $ctl
wait $ctl; rc=$?; pids=()
if [ $rc -eq 3 ] && [ "$(json_get "$tmp/ctl2.json" fault)" = requested ] &&
   grep -q 'damping requested by an operator command' "$tmp/ctl2.out"; then
  pass "emergency damping latches damping (exit 3, fault requested)"
else
  fail "emergency damping latches damping" "rc $rc; $(grep 'ended in' "$tmp/ctl2.out")"
fi
