#!/usr/bin/env bash
# lcm-spy decodes the project's types: lcm-spy (with build/stride_lcmtypes.jar on its
# CLASSPATH, as `make spy` starts it) under Xvfb inside a private network namespace, against
# build/lcmpub publishing one message of every stride type at 50 Hz on the standard channels.
# lcm-spy runs inside tests/sil/SpyTable.java (compiled here with javac), which prints lcm-spy's
# own channel table when it is stopped: each channel's type, messages received, undecodable.
# Passes when lcm-spy reports "Found N LCM types" with N >= the number of lcmtypes/*.lcm files,
# its table has a channel of each of those N types, each decoded (a stride type, messages
# received, none undecodable), it prints no exception, and a screenshot of its window is saved:
#   $BUILDDIR/test-results/spy/spy.png  (look at it: every STRIDE_* channel with its type)
# The replays (2, 3) decode every message of the log with lcm-spy's type lookup and the jar's
# classes (SpyTable decode) and want each of the log's channels in lcm-spy's table with the
# same type, received and none undecodable.
# Needs root for `ip netns` (LCM multicast never leaves the namespace).
set -u
cd "$(dirname "$0")/../.."
B=${BUILDDIR:-build}
OUT=${SPY_RESULTS:-$B/test-results/spy}
name="lcm-spy decodes the stride types (Xvfb, netns)"
fail() { echo "FAIL: $name: $*"; exit 1; }

for f in "$B/stride_lcmtypes.jar" "$B/lcmpub"; do
  [ -e "$f" ] || fail "$f is missing (make all first)"
done
for t in Xvfb java javac import ip; do
  command -v "$t" >/dev/null || fail "$t is not installed (make deps)"
done
[ "$(id -u)" = 0 ] || fail "needs root for ip netns"
n_types=$(ls lcmtypes/*.lcm | wc -l)

mkdir -p "$OUT"
rm -f "$OUT/spy.png" "$OUT/spy.out" "$OUT/lcmpub.out" "$OUT/xvfb.out"
rm -rf "$OUT/classes"
javac -Xlint:all -Werror -d "$OUT/classes" -cp /usr/share/java/lcm.jar tests/sil/SpyTable.java >"$OUT/javac.out" 2>&1 ||
  fail "javac tests/sil/SpyTable.java: $(head -3 "$OUT/javac.out")"
SPY_CP=/usr/share/java/lcm.jar:/usr/share/java/jchart2d.jar:$B/stride_lcmtypes.jar:$OUT/classes
# spy_start OUT: lcm-spy in SpyTable on the Xvfb display, in the namespace; its pid in $spy
spy_start() {
  DISPLAY=":$d" ip netns exec "$ns" java -Djava.net.preferIPv4Stack=true -cp "$SPY_CP" SpyTable spy >"$1" 2>&1 &
  spy=$!; pids+=($spy)
}
# spy_stop: ends lcm-spy, which prints its channel table ("channel NAME type CLASS received N
# undecodable E" lines, then "channels N") into its output
spy_stop() { kill -TERM "$spy" 2>/dev/null; wait "$spy" 2>/dev/null; }
# table_vs_log TABLE DECODED: every channel of the decoded log (SpyTable decode's lines) in
# lcm-spy's table with the same type, at least one message received and none undecodable.
# Prints what is wrong, or nothing.
table_vs_log() {
  awk '
    FNR == NR && $1 == "channel" { want[$2] = $4; logged[$2] = $6; next }
    FNR != NR && $1 == "channel" { got[$2] = $4; rx[$2] = $6; und[$2] = $8 }
    END {
      for (c in want) {
        if (!(c in got)) bad = bad " " c ": not in lcm-spy'"'"'s table;"
        else if (got[c] != want[c] || rx[c] < 1 || und[c] != 0)
          bad = bad " " c ": lcm-spy shows type " got[c] " received " rx[c] " undecodable " und[c] " (log: " want[c] ", " logged[c] ");"
      }
      printf "%s", bad
    }' "$2" "$1"
}
# decoded_summary DECODED: "CHANNEL TYPE N, ..." of the decoded log
decoded_summary() { awk '$1 == "channel" { printf "%s%s %s %s", (n++ ? ", " : ""), $2, $4, $6 }' "$1"; }
ns=stride-spy-$$
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null; done
  ip netns del "$ns" 2>/dev/null
}
trap cleanup EXIT
ip netns add "$ns" || fail "ip netns add failed"
ip netns exec "$ns" ip link set lo up || fail "lo up failed"
ip netns exec "$ns" ip route add 224.0.0.0/4 dev lo || fail "multicast route failed"
inns() { ip netns exec "$ns" "$@"; }

d=""
for n in $(seq 91 120); do
  if [ ! -e "/tmp/.X$n-lock" ] && [ ! -e "/tmp/.X11-unix/X$n" ]; then d=$n; break; fi
done
[ -n "$d" ] || fail "no free X display number"
ip netns exec "$ns" Xvfb ":$d" -screen 0 1400x700x24 -nolisten tcp >"$OUT/xvfb.out" 2>&1 &
pids+=($!)
for _ in $(seq 50); do [ -e "/tmp/.X11-unix/X$d" ] && break; sleep 0.1; done
[ -e "/tmp/.X11-unix/X$d" ] || fail "Xvfb did not start: $(tail -3 "$OUT/xvfb.out")"

ip netns exec "$ns" "$B/lcmpub" --count 0 --rate 50 >"$OUT/lcmpub.out" 2>&1 &
pids+=($!)
spy_start "$OUT/spy.out"

found=""
for _ in $(seq 300); do
  found=$(sed -nE 's/.*Found ([0-9]+) LCM types.*/\1/p' "$OUT/spy.out" | head -1)
  [ -n "$found" ] && break
  kill -0 "$spy" 2>/dev/null || break
  sleep 0.1
done
[ -n "$found" ] || fail "lcm-spy never printed 'Found N LCM types': $(tail -5 "$OUT/spy.out")"
# let it receive and tabulate a few seconds of traffic, then photograph the screen
sleep 6
kill -0 "$spy" 2>/dev/null ||
  fail "lcm-spy exited: $(grep -m 1 -E 'Exception|Error' "$OUT/spy.out" || tail -5 "$OUT/spy.out")"
kill -0 "${pids[1]}" 2>/dev/null || fail "lcmpub exited: $(tail -3 "$OUT/lcmpub.out")"
import -display ":$d" -window root "$OUT/spy.png" 2>>"$OUT/xvfb.out" || fail "screenshot failed"
[ -s "$OUT/spy.png" ] || fail "empty screenshot"
# the window is there: a black (empty) screen has mean 0, lcm-spy's light table far more
mean=$(convert "$OUT/spy.png" -colorspace Gray -format '%[fx:mean]' info: 2>/dev/null)
awk -v m="${mean:-0}" 'BEGIN { exit !(m > 0.2) }' || fail "the screenshot is blank (mean $mean)"
if grep -qE 'Exception|Error' "$OUT/spy.out"; then
  fail "lcm-spy printed an error: $(grep -m1 -E 'Exception|Error' "$OUT/spy.out")"
fi
[ "$found" -ge "$n_types" ] || fail "lcm-spy found $found types, lcmtypes/ has $n_types"
spy_stop
# lcm-spy's table: a channel of every type, each a stride type with messages and none undecodable
tab=$(awk '$1 == "channel" { n++; if ($4 ~ /^stride[.]/ && $6 >= 1 && $8 == 0) { ok++; t[$4] = 1 } else bad = bad " " $2 " (" $4 ", " $6 " received, " $8 " undecodable)" }
           END { for (k in t) nt++; printf "%d %d %d%s", n, ok, nt, bad }' "$OUT/spy.out")
read -r t_n t_ok t_types t_bad <<<"$tab"
[ "$t_n" -ge "$n_types" ] && [ "$t_ok" = "$t_n" ] && [ "$t_types" -ge "$n_types" ] ||
  fail "lcm-spy's table: $t_n channels, $t_ok decoded, $t_types types (want $n_types); not decoded:${t_bad:- none}"
echo "lcm-spy: Found $found LCM types; its table: $t_n channels, all decoded, $t_types types; screenshot $OUT/spy.png"
echo "PASS: $name"

# 2. walkctl's own traffic, recorded and replayed: walkctl --loopback --lcm (stand-in drives,
#    2 s of controller time, then its orderly stop) recorded by lcm-logger, the log replayed by
#    lcm-logplayer into a fresh lcm-spy. Screenshot: $OUT/spy_replay.png
name="lcm-spy decodes a replayed walkctl log"
kill "${pids[1]}" 2>/dev/null
wait "${pids[1]}" 2>/dev/null
pids=("${pids[0]}")
if [ ! -x "$B/walkctl" ]; then fail "$B/walkctl is missing"; fi
rm -f "$OUT/walkctl.lcmlog" "$OUT/spy_replay.png"
ip netns exec "$ns" lcm-logger -q -f "$OUT/walkctl.lcmlog" >"$OUT/logger.out" 2>&1 &
logger=$!; pids+=($logger)
sleep 0.5
ip netns exec "$ns" "$B/walkctl" --loopback --scenario straight --duration 2 --prio 0 --quiet \
  --lcm 'udpm://239.255.76.67:7667?ttl=0' >"$OUT/walkctl.out" 2>&1 || fail "walkctl: $(tail -2 "$OUT/walkctl.out")"
sleep 0.5
kill -INT "$logger"; wait "$logger" 2>/dev/null
[ -s "$OUT/walkctl.lcmlog" ] || fail "lcm-logger recorded nothing"
java -cp "$SPY_CP" SpyTable decode "$OUT/walkctl.lcmlog" >"$OUT/walkctl.decoded" 2>&1 ||
  fail "not every message of the log decodes with the jar's types: $(grep -E '^(messages|first failure)' "$OUT/walkctl.decoded" | tr '\n' ' ')"
spy_start "$OUT/spy_replay.out"
for _ in $(seq 300); do grep -q 'Found [0-9]* LCM types' "$OUT/spy_replay.out" && break; sleep 0.1; done
grep -q 'Found [0-9]* LCM types' "$OUT/spy_replay.out" || fail "lcm-spy never reported its types"
ip netns exec "$ns" lcm-logplayer "$OUT/walkctl.lcmlog" >"$OUT/logplayer.out" 2>&1 &
player=$!; pids+=($player)
sleep 4
import -display ":$d" -window root "$OUT/spy_replay.png" 2>>"$OUT/xvfb.out" || fail "screenshot failed"
wait "$player" 2>/dev/null; sleep 0.5
spy_stop
bad=$(table_vs_log "$OUT/spy_replay.out" "$OUT/walkctl.decoded")
[ -z "$bad" ] || fail "lcm-spy did not decode the replayed channels:$bad"
mean=$(convert "$OUT/spy_replay.png" -colorspace Gray -format '%[fx:mean]' info: 2>/dev/null)
awk -v m="${mean:-0}" 'BEGIN { exit !(m > 0.2) }' || fail "the screenshot is blank (mean $mean)"
if grep -qE 'Exception|Error' "$OUT/spy_replay.out"; then
  fail "lcm-spy printed an error: $(grep -m1 -E 'Exception|Error' "$OUT/spy_replay.out")"
fi
chans=$("$B/log2csv" "$OUT/walkctl.lcmlog" --list 2>/dev/null | awk '{ print $1 }' | sort | tr '\n' ' ')
case "$chans" in
  *STRIDE_JOINTS*STRIDE_WALK*) ;;
  *) fail "the walkctl log lacks its channels: $chans" ;;
esac
echo "lcm-spy: replayed $chans; decoded in the log and in lcm-spy's table: $(decoded_summary "$OUT/walkctl.decoded"); screenshot $OUT/spy_replay.png"
echo "PASS: $name"

# 3. a SIL run's log, when tests/sil/test_lcm_sil.sh has left one (walkctl and walksim over vcan,
#    walksim's ground truth among the channels): replayed into a fresh lcm-spy.
#    Screenshot: $OUT/spy_sil.png. Without that log this part does not run and counts nothing.
sil_log=$B/test-results/lcm-sil/run.lcmlog
if [ -s "$sil_log" ]; then
  name="lcm-spy decodes a replayed SIL log"
  java -cp "$SPY_CP" SpyTable decode "$sil_log" >"$OUT/sil.decoded" 2>&1 ||
    fail "not every message of the SIL log decodes with the jar's types: $(grep -E '^(messages|first failure)' "$OUT/sil.decoded" | tr '\n' ' ')"
  spy_start "$OUT/spy_sil.out"
  for _ in $(seq 300); do grep -q 'Found [0-9]* LCM types' "$OUT/spy_sil.out" && break; sleep 0.1; done
  grep -q 'Found [0-9]* LCM types' "$OUT/spy_sil.out" || fail "lcm-spy never reported its types"
  ip netns exec "$ns" lcm-logplayer "$sil_log" >"$OUT/logplayer_sil.out" 2>&1 &
  player=$!; pids+=($player)
  sleep 5
  import -display ":$d" -window root "$OUT/spy_sil.png" 2>>"$OUT/xvfb.out" || fail "screenshot failed"
  wait "$player" 2>/dev/null; sleep 0.5
  spy_stop
  bad=$(table_vs_log "$OUT/spy_sil.out" "$OUT/sil.decoded")
  [ -z "$bad" ] || fail "lcm-spy did not decode the replayed channels:$bad"
  mean=$(convert "$OUT/spy_sil.png" -colorspace Gray -format '%[fx:mean]' info: 2>/dev/null)
  awk -v m="${mean:-0}" 'BEGIN { exit !(m > 0.2) }' || fail "the screenshot is blank (mean $mean)"
  if grep -qE 'Exception|Error' "$OUT/spy_sil.out"; then
    fail "lcm-spy printed an error: $(grep -m1 -E 'Exception|Error' "$OUT/spy_sil.out")"
  fi
  "$B/log2csv" "$sil_log" --list 2>/dev/null | grep -q '^STRIDE_SIM_TRUTH sim_truth ' ||
    fail "the SIL log has no STRIDE_SIM_TRUTH"
  echo "lcm-spy: replayed $sil_log; decoded in the log and in lcm-spy's table: $(decoded_summary "$OUT/sil.decoded"); screenshot $OUT/spy_sil.png"
  echo "PASS: $name"
fi
