#!/usr/bin/env bash
# tests/sil/lcm_sil_commands_inner.sh OUT [FWD_M TURN_LEN_M TURN_RAD] — the part of tests/sil/test_lcm_sil_commands.sh that
# runs inside `sil/run exec` (vcan0..3 and LCM multicast on that environment's loopback; not a
# test of its own). walksim (an empty step file: stand, walk from t = 3 s, rest 1 s) is the time
# master; walkctl --clock sync --commands --key on the same empty step file stands the robot up
# and, from t = 3 s, walks in place until commands arrive. Commands go out signed (a key made
# here, in a private directory of this environment's /tmp) with lcmpub --commands --key at given
# simulated times (read from walksim's trajectory CSV):
#   forward (seq 1: 4 steps of FWD_M = 0.1 m) and turn (seq 2: 4 steps of TURN_LEN_M = 0.05 m
#   turning TURN_RAD = 0.2 rad, by default) at
#   once, then 10 000 hostile commands in 5 bursts (the last one a flood with no gap) while
#   those steps are walked, then stop (seq 10, a gap in the numbers: accepted, noted).
# The legs' ZMP compensation looks 0.8 s ahead on the controller's own pattern (mbzmp.h), so
# a commanded step is walked 0.8 s after it arrives (ctrl.h).
# Each lcmpub also listens for the answers to its commands (--answers: ans-NAME.lcmlog, in
# arrival order): on the VM's one CPU, lcm-logger beside two busy processes falls behind a
# 2000-answer burst and drops some (liblcm's subscription queue), while lcmpub drains its own
# between sends.
# Leaves in OUT: sim.json, traj.csv, ctl.json, walkctl.log, walksim.log, cmd.lcmlog (STRIDE_CMD*,
# STRIDE_EVENT, STRIDE_WALK), ans-*.lcmlog, hostile.txt, times.txt (the phases' simulated times),
# inner.log.
set -u
out=$1
FWD_M=${2:-0.1} TURN_LEN_M=${3:-0.05} TURN_RAD=${4:-0.2}
B=${BUILDDIR:-build}
URL='udpm://239.255.76.67:7667?ttl=0&recv_buf_size=8388608'
CAN=vcan0,vcan1,vcan2,vcan3
log() { echo "inner: $(date +%T) $*" >>"$out/inner.log"; }
: >"$out/inner.log"
: >"$out/times.txt"
# In the VM (its own kernel, nothing else on it) the receive buffers may grow to the 8 MB the URL
# asks for: a 2000-command flood is ~300 kB, past the default cap (rmem_max, ~208 kB), and a
# datagram the kernel drops never reaches walkctl to be counted. Natively the cap is the host's
# and stays: a loss there shows as a FAIL with the numbers.
[ "${STRIDE_SIL_ENV:-}" = vm ] && { echo 16777216 >/proc/sys/net/core/rmem_max; } 2>>"$out/inner.log"
log "environment ${STRIDE_SIL_ENV:-?}, net.core.rmem_max $(cat /proc/sys/net/core/rmem_max 2>/dev/null)"
pids=()
keydir=$(mktemp -d)
key=$keydir/robot.key
(umask 077; { od -An -tx1 -N32 /dev/urandom | tr -d ' \n'; echo; } >"$key")
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done; rm -rf "$keydir"; }
trap cleanup EXIT

# the hostile 10 000: every line carries the reason it must be refused with (its last field)
# seq 1 and 2 are the accepted forward and turn: reusing them is a replay (2) or stale (1, 0, <0)
awk 'BEGIN { srand(11); for (i = 0; i < 10000; i++) { s = 100000 + i; r = i % 12
  if (r == 0)       print s, 1, 2, "nan", 0, 0, 0, 0, 0, "# 4"
  else if (r == 1)  print s, 2, 3, 0, 0, 0, (rand() < 0.5 ? "inf" : "-inf"), 0, 0, "# 4"
  else if (r == 2)  print s, 1, 1, 0.1, 0, "nan", 0, 0, 0, "# 4"
  else if (r == 3)  print s, 1, 1, 0, 1e300, 0, 0, 0, 0, "# 5"
  else if (r == 4)  print s, 2, 4, 0, 0, 0, 0, 0, -1e9, "# 5"
  else if (r == 5)  print s, 1, 2, 0.31, 0, 0, 0, 0, 0, "# 5"
  else if (r == 6)  print s, 5 + int(rand() * 100), 1, 0.1, 0, 0, 0, 0, 0, "# 2"
  else if (r == 7)  print s, 1, (rand() < 0.5 ? 0 : 9), 0.1, 0, 0, 0, 0, 0, "# 3"
  else if (r == 8)  print 2, 1, 2, 0.25, 0, 0.35, 0, 0, 0, "# 7"
  else if (r == 9)  print 1, 1, 2, 0.25, 0, -0.35, 0, 0, 0, "# 8"
  else if (r == 10) print 0, 2, 3, 0, 0, 0, 0.4, 0, 0.5, "# 8"
  else              print -int(rand() * 1000000) - 1, 1, 1, 0.2, 0, 0, 0, 0, 0, "# 8" } }' >"$out/hostile.txt"
for k in 0 1 2 3 4; do sed -n "$((k * 2000 + 1)),$((k * 2000 + 2000))p" "$out/hostile.txt" >"$out/.h$k.txt"; done
echo "1 1 4 $FWD_M 0 0 0 0 0 0" >"$out/.fwd.txt"
echo "2 1 4 $TURN_LEN_M 0 $TURN_RAD 0 0 0" >"$out/.turn.txt"
echo "# no steps of its own: the walk is the commands'" >"$out/.none.txt"
echo "10 3 0 0 0 0 0 0 0" >"$out/.stop.txt"

# simulated time: the first field of the last whole row of walksim's trajectory CSV
simt() { tail -n 2 "$out/traj.csv" 2>/dev/null | awk -F, 'NF == 29 && $1 ~ /^[0-9.]+$/ { t = $1 } END { print t + 0 }'; }
wait_simt() { # wait_simt T LIMIT_S: until simulated time >= T (0: gave up after LIMIT_S wall seconds)
  local s=$SECONDS
  while awk -v t="$(simt)" -v w="$1" 'BEGIN { exit !(t < w) }'; do
    [ $((SECONDS - s)) -ge "$2" ] && { log "gave up waiting for t = $1 (at $(simt))"; return 1; }
    kill -0 "$ctl" 2>/dev/null || { log "walkctl gone while waiting for t = $1"; return 1; }
    sleep 0.2
  done
  return 0
}
send() { # send NAME FILE GAP_MS
  local t0; t0=$(simt)
  "$B/lcmpub" --url "$URL" --commands "$2" --key "$key" --gap-ms "$3" --answers "$out/ans-$1.lcmlog" \
    >>"$out/inner.log" 2>&1 || log "lcmpub $1 failed"
  echo "$1 $t0 $(simt) $SECONDS" >>"$out/times.txt"
  log "sent $1 ($(wc -l <"$2") commands) sim t $t0 .. $(simt)"
}

lcm-logger -q -f -c 'STRIDE_CMD.*|STRIDE_EVENT|STRIDE_WALK' --lcm-url="$URL" "$out/cmd.lcmlog" \
  >"$out/lcm-logger.log" 2>&1 &
logger=$!; pids+=($logger)
"$B/walksim" --can "$CAN" --steps "$out/.none.txt" --results "$out/sim.json" --traj "$out/traj.csv" \
  --traj-every 5 --idle-s 3 >"$out/walksim.log" 2>&1 &
sim=$!; pids+=($sim)
candump -n 1 -T 10000 vcan0,080:7FF >/dev/null 2>&1 || log "no SYNC from walksim within 10 s"
"$B/walkctl" --can "$CAN" --clock sync --steps "$out/.none.txt" --commands --key "$key" --lcm "$URL" \
  --lcm-rate JOINTS=0,WALK=10,TIMING=1,CAN=1 --results "$out/ctl.json" >"$out/walkctl.log" 2>&1 &
ctl=$!; pids+=($ctl)
log "started walksim $sim, walkctl $ctl"

# the walk (in place) starts at t = 3 s; forward and turn go out together (the bucket holds 5),
# the hostile ones while those 8 steps are walked; the stop once they are done (8 x 0.5 s)
ok=1
wait_simt 3.1 200 || ok=0
[ $ok = 1 ] && send forward "$out/.fwd.txt" 0
[ $ok = 1 ] && send turn "$out/.turn.txt" 0
if [ $ok = 1 ]; then
  t_go=$(simt)
  echo "hostile_begin $t_go" >>"$out/times.txt"
  for k in 0 1 2 3; do send "hostile$k" "$out/.h$k.txt" 1; done
  send flood "$out/.h4.txt" 0
  echo "hostile_end $(simt)" >>"$out/times.txt"
  wait_simt "$(awk -v t="$t_go" 'BEGIN { print t + 5.0 }')" 300
fi
send stop "$out/.stop.txt" 0
for _ in $(seq 900); do kill -0 "$ctl" 2>/dev/null || break; sleep 0.2; done
kill -0 "$ctl" 2>/dev/null && { log "walkctl still running 180 s after the stop: SIGINT"; kill -INT "$ctl"; }
wait "$ctl"; echo "walkctl_exit $?" >>"$out/times.txt"
for _ in $(seq 300); do kill -0 "$sim" 2>/dev/null || break; sleep 0.2; done
kill -0 "$sim" 2>/dev/null && { log "walksim still running: SIGINT"; kill -INT "$sim"; }
wait "$sim"; echo "walksim_exit $?" >>"$out/times.txt"
sleep 0.5
kill -INT "$logger" 2>/dev/null; wait "$logger" 2>/dev/null
pids=()
rm -f "$out"/.h?.txt "$out/.fwd.txt" "$out/.turn.txt" "$out/.stop.txt" "$out/.none.txt"
log "done"
exit 0
