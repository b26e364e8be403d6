#!/usr/bin/env bash
# tests/sil/test_vcan_faults.sh — CAN faults written by walksim over vcan, seen by walkctl
# (sil/run stand, walksim with --world: one boot of the environment, a short scenario).
# The world file: error-warning frames on every bus (1% of the ticks) and bus 2 off from 2.5 s
# (the stand ramp) for 0.1 s. walksim writes them as SocketCAN error frames (CAN_ERR_FLAG:
# CAN_ERR_CRTL with the warning bits, CAN_ERR_BUSOFF, CAN_ERR_RESTARTED), vcan hands them to
# walkctl's sockets (their error mask admits those classes), and walkctl's controller
#  - counts the error frames (its counters' rx_err_frames, its buses' err_frames) without a
#    fault until the bus-off,
#  - latches damping with fault bus-off on bus 2 within 5 ticks of 2.5 s (the error frame goes
#    out after the simulator's step of tick 2500 and is read on the controller's next tick;
#    the SYNC clock may put the two a tick apart),
#  - ends through the fault: damping, every drive out of motor mode, walksim exit 0 and walkctl
#    exit 3 (walkctl's status for a run ended by a fault; sil/run then exits non-zero).
set -u
cd "$(dirname "$0")/../.." || exit 1
. tests/sil/json_get.sh
BUILDDIR=${BUILDDIR:-build}
export BUILDDIR
pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; }
b=$(readlink -f "$BUILDDIR")
[ -x "$b/walksim" ] && [ -x "$b/walkctl" ] || { fail "vcan-faults: walksim / walkctl not built"; exit 0; }
dir=$(mktemp -d /tmp/stride-vcan-faults.XXXXXX)
trap 'rm -rf "$dir"' EXIT
printf 'seed 1\ncan bus=all error=0.01\ncan bus=2 busoff=2.5,0.1\n' >"$dir/faults.wf"
# walksim with the world file (the results directory is writable inside the environment)
printf '#!/bin/sh\nexec "%s/walksim" --world "%s/faults.wf" "$@"\n' "$b" "$dir" >"$dir/walksim"
chmod +x "$dir/walksim"
STRIDE_WALKSIM=$dir/walksim sil/run stand --results "$dir" --timeout "${SIL_TIMEOUT:-1200}" --no-progress 2>"$dir/.runner.err"
rc=$?
sed 's/^/  | /' "$dir/.runner.err" | tail -n 12
if [ ! -s "$dir/sim.json" ] || [ ! -s "$dir/ctl.json" ]; then
  fail "vcan-faults: sil/run stand exited $rc without both results (see above)"
  exit 0
fi
sv() { json_get "$dir/sim.json" "$1"; }
cv() { json_get "$dir/ctl.json" "$1"; }
cnt() { json_get "$dir/ctl.json" "counters.$1"; }
# walkctl's per-bus counters as A/B/C/D
per_bus() { json_get "$dir/ctl.json" "buses.*.$1" | paste -sd/; }
[ "$(sv world)" = "$dir/faults.wf" ] && pass "vcan-faults: walksim ran the world file ($(sv can_error_frames) error frames written, $(sv can_busoff_ticks) bus-off ticks)" ||
  fail "vcan-faults: walksim's world: '$(sv world)', want $dir/faults.wf"
se=$(sv can_error_frames); ce=$(cnt rx_err_frames)
if [ -n "$ce" ] && [ "${ce:-0}" -ge 3 ] && [ "$ce" -le "${se:-0}" ]; then
  pass "vcan-faults: walkctl saw $ce of the $se error frames walksim wrote (err_frames per bus $(per_bus err_frames); any missing came after its last tick)"
else
  fail "vcan-faults: error frames" "walkctl counted '$ce', walksim wrote '$se' (want 3 <= counted <= written); $(grep -i 'error frames' "$dir/walksim.log" | head -n 1)"
fi
f=$(cv fault); fb=$(cv fault_bus); ft=$(cv fault_t_s)
if [ "$f" = bus-off ] && [ "$fb" = 2 ] && awk -v t="$ft" 'BEGIN { exit !(t >= 2.4985 && t <= 2.5055) }'; then
  pass "vcan-faults: walkctl latched bus-off on bus $fb at $ft s on its own clock (bus_off per bus $(per_bus bus_off)), damping: $(cv damping_reason)"
else
  fail "vcan-faults: bus-off" "walkctl's fault '$f' on bus '$fb' at '$ft' s (want bus-off on 2 in 2.4985 .. 2.5055 s); $(cv damping_reason)"
fi
dt=$(sv damping_t_s)
ex=$(sed -nE 's/.*walksim exit ([0-9]+), walkctl exit ([0-9]+).*/\1 \2/p' "$dir/.runner.err" | tail -n 1)
if [ "$ex" = "0 3" ] && [ "$(sv all_exited)" = 1 ] && awk -v d="$dt" 'BEGIN { exit !(d >= 2.4985 && d <= 2.5065) }'; then
  pass "vcan-faults: the drives got damping at $dt s (simulator's clock) and every drive left motor mode; walksim exit 0, walkctl exit 3 (ended by a fault)"
else
  fail "vcan-faults: the end" "exit statuses (walksim walkctl) '$ex', want '0 3'; damping at '$dt' s, all exited '$(sv all_exited)'"
fi
