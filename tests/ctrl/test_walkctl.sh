#!/usr/bin/env bash
# tests/ctrl/test_walkctl.sh — the walkctl process on its own, without CAN: --loopback (the
# in-memory bus with in-process stand-in drives). Checks the command line (--help, one-line
# errors with exit status 2), a whole scenario to the end (results file), SIGTERM going through
# damping and exit, the bus-load refusal with what would fit, running without real-time
# privileges (said once, runs anyway), and the aarch64 build under qemu-aarch64 when it exists.
# Prints PASS/FAIL lines for tests/run.
set -u
cd "$(dirname "$0")/../.." || exit 1
BUILDDIR=${BUILDDIR:-build}
W=$BUILDDIR/walkctl
tmp=$(mktemp -d)
chmod 777 "$tmp" # the unprivileged run writes its results here
trap 'rm -rf "$tmp"' EXIT
pass() { echo "PASS: walkctl $1"; }
fail() { echo "FAIL: walkctl $1: $2"; }

if [ ! -x "$W" ]; then
  fail build "$W is not built (make BUILDDIR=$BUILDDIR $W)"
  exit 1
fi
# json PATH FILE: the value at PATH (tests/sil/json_get.sh: a key, keys.and.indexes, '*' for every
# element, one a line), as the file writes it
. tests/sil/json_get.sh
json() { json_get "$2" "$1"; }

# ---- command line -------------------------------------------------------------------------
if "$W" --help >"$tmp/help" 2>&1 && grep -q -- '--drive-pd' "$tmp/help" && grep -q -- '--clock' "$tmp/help"; then
  pass "--help prints the options and exits 0"
else
  fail "--help" "status or text wrong: $(head -2 "$tmp/help")"
fi
bad=0
for args in "--bogus" "--loopback --rate abc" "--loopback --rate 0" "--loopback --prio 100" \
            "--loopback --kp-scale -1" "--loopback --clock wall" "" "--loopback --can vcan0" \
            "--loopback --prio" "--loopback extra" "--loopback --scenario stand --steps x.txt" \
            "--loopback --scenario nosuch" "--loopback --steps /nonexistent/steps.txt" \
            "--loopback --duration -3" "--can a,b,c,d,e" "--loopback --ff gravityish" \
            "--loopback --torso-k -1"; do
  # shellcheck disable=SC2086
  "$W" $args >"$tmp/out" 2>"$tmp/err"
  rc=$?
  lines=$(wc -l <"$tmp/err")
  if [ "$rc" -ne 2 ] || [ "$lines" -ne 1 ]; then
    fail "bad option '$args'" "exit $rc with $lines stderr lines (want 2 and 1): $(head -2 "$tmp/err")"
    bad=1
  fi
done
[ "$bad" = 0 ] && pass "every bad command line gives one line on stderr and exit status 2"

# a step file with a bad line: the error names the line, nothing runs
printf '0.1 0 0\n0.1 0 0\n0.1 zero 0\n' >"$tmp/bad.steps"
printf '0.1 0 0\n9.0 0 0\n' >"$tmp/far.steps"
"$W" --loopback --steps "$tmp/bad.steps" >"$tmp/out" 2>"$tmp/err"; rc1=$?
"$W" --loopback --steps "$tmp/far.steps" >"$tmp/out" 2>"$tmp/err2"; rc2=$?
if [ "$rc1" -eq 2 ] && grep -q 'line 3' "$tmp/err" && [ "$rc2" -eq 2 ] && grep -q 'line 2' "$tmp/err2" &&
   grep -q 'limits' "$tmp/err2"; then
  pass "a bad step file is refused with its line: $(head -1 "$tmp/err"); $(head -1 "$tmp/err2")"
else
  fail "bad step file" "exit $rc1/$rc2: $(head -1 "$tmp/err") / $(head -1 "$tmp/err2")"
fi

# ---- a whole scenario ---------------------------------------------------------------------
"$W" --loopback --scenario straight --prio 0 --quiet --results "$tmp/straight.json" >"$tmp/out" 2>&1
rc=$?
if [ "$rc" -eq 0 ] && [ "$(json mode_final "$tmp/straight.json")" = done ] &&
   [ "$(json mode_reached "$tmp/straight.json")" = stop ] && [ "$(json fault "$tmp/straight.json")" = none ] &&
   json 'modes.*.mode' "$tmp/straight.json" | grep -qx walk && json 'modes.*.mode' "$tmp/straight.json" | grep -qx exit; then
  pass "straight scenario over loopback drives: enable, stand, walk, stop, damping, exit, done"
else
  fail "straight scenario" "exit $rc, final $(json mode_final "$tmp/straight.json"), fault $(json fault "$tmp/straight.json")"
fi
# the pattern COM in the results ([t, x, y, z] rows): every 10 ms while walking, and the walk went forward
n_com=$(json 'com_pattern.*.0' "$tmp/straight.json" | wc -l)
x_end=$(json 'com_pattern.*.1' "$tmp/straight.json" | tail -n 1)
if [ "$n_com" -gt 100 ] && awk -v x="$x_end" 'BEGIN { exit !(x > 0.5) }'; then
  pass "results hold the pattern COM every 10 ms ($n_com samples, ends at x = $x_end m)"
else
  fail "results COM" "$n_com samples, last x $x_end"
fi
if grep -q 'compute per tick: n [0-9]' "$tmp/out" && grep -q 'wake-up latency: n [0-9]' "$tmp/out"; then
  pass "prints the latency and compute histograms at exit"
else
  fail "histograms" "$(tail -3 "$tmp/out")"
fi

# ---- SIGTERM: damping, then exit motor mode ------------------------------------------------
"$W" --loopback --scenario circle --prio 0 --quiet --results "$tmp/term.json" >"$tmp/out" 2>&1 &
pid=$!
sleep 4
kill -TERM "$pid"
wait "$pid"
rc=$?
modes=$(json 'modes.*.mode' "$tmp/term.json" | tr '\n' ' ')
if [ "$rc" -eq 0 ] && [ "$(json mode_final "$tmp/term.json")" = done ] &&
   [ "$(json loopback_drives_in_motor_mode "$tmp/term.json")" = 0 ] &&
   json damping_reason "$tmp/term.json" | grep -q 'signal 15' && echo "$modes" | grep -q 'damping exit done $'; then
  pass "SIGTERM while walking goes through damping and exit motor mode, no drive left in motor mode ($modes)"
else
  fail "SIGTERM" "exit $rc, modes $modes, reason $(json damping_reason "$tmp/term.json")"
fi

# ---- bus load refusal -------------------------------------------------------------------------
"$W" --loopback --rate 1100 --prio 0 >"$tmp/out" 2>"$tmp/err"
rc=$?
if [ "$rc" -eq 2 ] && grep -q 'refusing the layout: bus 1' "$tmp/err" && grep -q 'fit' "$tmp/err"; then
  pass "a layout over 80% (1100 Hz) is refused with what would fit: $(grep -m1 'bus 1' "$tmp/err" | cut -c1-110)"
else
  fail "bus load refusal" "exit $rc: $(cat "$tmp/err")"
fi
if "$W" --loopback --scenario stand --prio 0 >"$tmp/out" 2>&1 && grep -q 'bus 1: 3 joints at 1000 Hz = 78.4%' "$tmp/out"; then
  pass "prints each bus's worst-case load at start-up (bus 1 78.4% with the IMU frame)"
else
  fail "bus load print" "$(grep load "$tmp/out")"
fi

# ---- without real-time privileges -------------------------------------------------------------
if [ "$(id -u)" = 0 ] && command -v setpriv >/dev/null; then
  setpriv --reuid=65534 --regid=65534 --clear-groups "$W" --loopback --scenario stand --prio 80 \
    --quiet --results "$tmp/nopriv.json" >"$tmp/out" 2>&1
  rc=$?
  nfifo=$(grep -c 'SCHED_FIFO priority 80 refused' "$tmp/out")
  if [ "$rc" -eq 0 ] && [ "$nfifo" -eq 1 ] && [ "$(json mode_final "$tmp/nopriv.json")" = done ]; then
    pass "without privileges it says so once ($(grep -c '^rt:' "$tmp/out") rt: lines) and runs to the end"
  else
    fail "without privileges" "exit $rc, $nfifo SCHED_FIFO lines: $(head -3 "$tmp/out")"
  fi
else
  echo "walkctl: not root: the unprivileged run is what this run already is"
  "$W" --loopback --scenario stand --prio 80 --quiet >"$tmp/out" 2>&1 && pass "runs without root" ||
    fail "without privileges" "$(head -3 "$tmp/out")"
fi

# ---- no allocation in the loop: the heap use of a 4.5 s run and a 10.6 s run is the same --------
if command -v valgrind >/dev/null; then
  allocs() {
    valgrind --tool=memcheck --error-exitcode=99 "$W" --loopback --scenario "$1" --prio 0 --quiet \
      >"$tmp/vg-$1" 2>&1
    echo "$? $(sed -n 's/.*total heap usage: \([0-9,]*\) allocs.*/\1/p' "$tmp/vg-$1")"
  }
  read -r rc1 a1 < <(allocs stand)
  read -r rc2 a2 < <(allocs straight)
  if [ "$rc1" = 0 ] && [ "$rc2" = 0 ] && [ -n "$a1" ] && [ "$a1" = "$a2" ]; then
    t1=$(sed -n 's/^walkctl: \([0-9]*\) ticks.*/\1/p' "$tmp/vg-stand"); t2=$(sed -n 's/^walkctl: \([0-9]*\) ticks.*/\1/p' "$tmp/vg-straight")
    pass "no allocation in the loop: $a1 heap allocations for $t1 ticks and for $t2 (valgrind, 0 errors)"
  else
    fail "allocation in the loop" "stand: exit $rc1, $a1 allocs; straight: exit $rc2, $a2 allocs"
  fi
else
  fail "allocation in the loop" "valgrind not installed (make deps)"
fi

# ---- --clock sync over vcan (sil/run: native vcan or the VM) with no simulator: it gives up ----
if [ -x sil/run ]; then
  rdir=$(mktemp -d "$PWD/$BUILDDIR/walkctl-synclost.XXXXXX")
  sil/run exec --timeout 120 -- "$W" --can vcan0,vcan1,vcan2,vcan3 --clock sync --scenario stand \
    --sync-timeout 500 --prio 0 --results "$rdir/ctl.json" >"$tmp/out" 2>&1
  rc=$?
  if [ "$rc" -eq 3 ] && json damping_reason "$rdir/ctl.json" | grep -q 'no SYNC for 500 ms' &&
     [ "$(json sync_lost "$rdir/ctl.json")" = true ] && [ "$(json mode_final "$rdir/ctl.json")" = done ] &&
     [ "$(json counters.tx_frames "$rdir/ctl.json")" = 0 ]; then
    pass "--clock sync without a simulator gives up after --sync-timeout with exit 3, having sent nothing ($(grep -m1 'environment:' "$tmp/out" | cut -c1-60))"
  else
    fail "sync lost" "exit $rc: $(tail -3 "$tmp/out")"
  fi
  rm -rf "$rdir"
else
  fail "sync lost" "sil/run is missing"
fi

# ---- the aarch64 build, under qemu-aarch64 ------------------------------------------------------
A=$BUILDDIR/aarch64/walkctl
if [ -x "$A" ]; then
  S=$PWD/$BUILDDIR/aarch64/sysroot
  q=(qemu-aarch64 -L /usr/aarch64-linux-gnu -E "LD_LIBRARY_PATH=$S/usr/lib/aarch64-linux-gnu:$S/lib/aarch64-linux-gnu")
  if file "$A" | grep -q 'ARM aarch64' &&
     "${q[@]}" "$A" --loopback --scenario stand --prio 0 --quiet --results "$tmp/a64.json" >"$tmp/out" 2>&1 &&
     [ "$(json mode_final "$tmp/a64.json")" = done ]; then
    pass "the aarch64 walkctl (linked with liblcm from the arm64 sysroot) runs the stand scenario under qemu-aarch64"
  else
    fail "aarch64" "$(file "$A" | cut -c1-80); $(tail -2 "$tmp/out")"
  fi
else
  fail "aarch64" "$A is not built (make BUILDDIR=$BUILDDIR cross-aarch64)"
fi
