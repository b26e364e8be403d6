#!/usr/bin/env bash
# make bench — what the controller costs, and how well its loop wakes up.
#
#  1. bench_tick: nanoseconds per tick of the full ctrl_tick and of its parts (pattern, COM
#     tracking, 12-joint IK, PD, MIT encode/decode), stand-in drives in the process.
#  2. The same walking ticks under valgrind --tool=callgrind, collecting only inside
#     bench_walk_ticks(): instructions per tick, inclusive, per part (the look-ahead's COM
#     tracking, inside mbzmp_update, is counted in the tracking lines too); then the plain tick
#     (3D-LIPM COM and PD only: no legs' compensation, feed-forward, torso feedback or state
#     estimate). Then the worst single tick beside the typical one, per case: a cold start, a
#     push (a step in the measured joint angles), a re-plan (a command accepted mid-walk), a start
#     (a command accepted standing), with the stabiliser off and on (bench_tick --worst: a
#     callgrind dump per tick).
#  3. walkctl --loopback --clock monotonic (the in-memory bus with in-process stand-in drives:
#     no CAN needed) for BENCH_SECONDS (default 10) beside cyclictest (rt-tests) with the same
#     period and SCHED_FIFO priority, both at once; their wake-up latency distributions (p50,
#     p99, max) and the ratio walkctl / cyclictest.
#  6. ctrl_tick's worst stack depth (gcc's frame sizes along its deepest call path through the
#     core, tests/bench/stack_depth.py) beside the stack walkctl prefaults, and the margin; the
#     stack the ticks touch, measured on a painted stack (bench_tick --stack), beside it; the
#     same static sum for the Cortex-M4F build of the core (make cross-mcu).
# A benchmark, not a test: it prints numbers; it fails only when a program cannot run.
# While the long parts run (2, 5) their progress goes to stderr (sil/progress.sh: one line
# rewritten in place on a terminal, a line every 5 s otherwise; STRIDE_PROGRESS=off for none).
#
# usage: tests/bench/bench.sh BUILDDIR
set -u
B=${1:-build}
SECS=${BENCH_SECONDS:-10}
PRIO=${BENCH_PRIO:-80}
RATE=${BENCH_RATE:-1000}
CG_TICKS=2000
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
here=$(cd "$(dirname "$0")/../.." && pwd)
. "$here/tests/sil/json_get.sh"
. "$here/sil/progress.sh"
# the reports on a descriptor of their own, so that redirecting a program leaves them on stderr
exec 3>&2
export STRIDE_PROGRESS_FD=3
progress_init || exit 1
bench=$B/bench/bench_tick
walkctl=$B/walkctl
for p in "$bench" "$walkctl"; do
  [ -x "$p" ] || { echo "bench: $p is not built" >&2; exit 1; }
done

echo "== 1. cost per tick, wall clock"
"$bench" || exit 1

echo
echo "== 2. cost per tick, instructions (valgrind --tool=callgrind, $CG_TICKS walking ticks)"
if ! command -v valgrind >/dev/null; then
  echo "bench: valgrind not installed (make deps)"; exit 1
fi
progress_run "bench: callgrind, $CG_TICKS walking ticks (1 of 3)" \
  valgrind --tool=callgrind --toggle-collect=bench_walk_ticks --callgrind-out-file="$tmp/cg.out" \
  "$bench" --callgrind "$CG_TICKS" >"$tmp/cg.log" 2>&1 || { cat "$tmp/cg.log"; exit 1; }
callgrind_annotate --inclusive=yes "$tmp/cg.out" >"$tmp/cg.txt" 2>/dev/null
# inclusive Ir of a function (first line that names it, also as a compiler clone such as
# name.isra.0), divided by the ticks
per_tick() {
  awk -v fn="$1" -v n="$CG_TICKS" '
    { for (i = 1; i <= NF; i++) if ($i ~ (":" fn "([.][a-z]+[.][0-9]+)?$")) { gsub(",", "", $1); printf "%.0f", $1 / n; exit } }' "$tmp/cg.txt"
}
printf '  %-44s %8s instructions\n' "full ctrl_tick (walking)" "$(per_tick ctrl_tick)"
printf '  %-44s %8s\n' "legs' dynamics compensation (mbzmp_update)" "$(per_tick mbzmp_update)"
printf '  %-44s %8s\n' "  its link COMs (invdyn_link_coms_from_frames)" "$(per_tick invdyn_link_coms_from_frames)"
printf '  %-44s %8s\n' "inverse dynamics (invdyn_torques_posture)" "$(per_tick invdyn_torques_posture)"
printf '  %-44s %8s\n' "its frames, the tracker's (kin_tracker_fk)" "$(per_tick kin_tracker_fk)"
printf '  %-44s %8s\n' "its link COMs (invdyn_posture_from_frames)" "$(per_tick invdyn_posture_from_frames)"
printf '  %-44s %8s\n' "pattern (gait_sample)" "$(per_tick gait_sample)"
printf '  %-44s %8s\n' "COM tracking (kin_track_com, includes the IK)" "$(per_tick kin_track_com)"
printf '  %-44s %8s\n' "  leg IK of its steps (kin_ik_solve)" "$(per_tick kin_ik_solve)"
printf '  %-44s %8s\n' "  joint angles of its solution (kin_ik_angles)" "$(per_tick kin_ik_angles)"
printf '  %-44s %8s\n' "joint rates (kin_rates_fd)" "$(per_tick kin_rates_fd)"
printf '  %-44s %8s\n' "PD, 12 joints (pd_torque)" "$(per_tick pd_torque)"
printf '  %-44s %8s\n' "encode, 12 commands (servo_encode_cmd_checked)" "$(per_tick servo_encode_cmd_checked)"
printf '  %-44s %8s\n' "decode, 12 replies (servo_decode_reply_checked)" "$(per_tick servo_decode_reply_checked)"
printf '  %-44s %8s\n' "state estimate (est_update)" "$(per_tick est_update)"
printf '  %-44s %8s\n' "  its FK of the measured angles (kin_legs_fk)" "$(per_tick kin_legs_fk)"
printf '  %-44s %8s\n' "  its whole-body COM (kin_body_com_frames)" "$(per_tick kin_body_com_frames)"
progress_run "bench: callgrind, $CG_TICKS walking ticks with --stab (2 of 3)" \
  valgrind --tool=callgrind --toggle-collect=bench_walk_ticks --callgrind-out-file="$tmp/cg.out" \
  "$bench" --callgrind "$CG_TICKS" --stab >"$tmp/cg.log" 2>&1 || { cat "$tmp/cg.log"; exit 1; }
callgrind_annotate --inclusive=yes "$tmp/cg.out" >"$tmp/cg.txt" 2>/dev/null
printf '  %-44s %8s\n' "ctrl_tick with the stabiliser (--stab)" "$(per_tick ctrl_tick)"
printf '  %-44s %8s\n' "  the stabiliser (stab_update)" "$(per_tick stab_update)"
progress_run "bench: callgrind, $CG_TICKS plain ticks (3 of 3)" \
  valgrind --tool=callgrind --toggle-collect=bench_walk_ticks --callgrind-out-file="$tmp/cg.out" \
  "$bench" --callgrind "$CG_TICKS" --plain >"$tmp/cg.log" 2>&1 || { cat "$tmp/cg.log"; exit 1; }
callgrind_annotate --inclusive=yes "$tmp/cg.out" >"$tmp/cg.txt" 2>/dev/null
printf '  %-44s %8s\n' "plain ctrl_tick (3D-LIPM COM, PD only)" "$(per_tick ctrl_tick)"
echo "  (aim: under 20000 instructions per tick)"
echo "  worst single tick per case (bench_tick --worst: a callgrind dump per tick; typical: the"
echo "  median tick of the case; cold: 4 s from ctrl_init; push: every measured joint angle"
echo "  0.03 rad off for 0.1 s mid-walk, 1.5 s from it; replan: a step command accepted mid-walk,"
echo "  1.5 s from it, its ctrl_push_steps counted in the first tick; start: the same command standing"
echo "  (scenario stand), the walk starting at once and the compensation's look-ahead catching up at"
echo "  two samples a tick; first 0.1s: the worst of the case's first 100 ticks)"
printf '  %-7s %-5s %9s %9s %11s  %s\n' case stab typical worst "first 0.1s" "worst at"
for wcase in cold push replan start; do
  for wstab in off on; do
    rm -rf "$tmp/w" && mkdir "$tmp/w"
    sopt=(); [ "$wstab" = on ] && sopt=(--stab)
    if ! valgrind --tool=callgrind --collect-atstart=no --dump-line=no --callgrind-out-file="$tmp/w/cg.out" \
         "$bench" --worst "$wcase" "${sopt[@]}" >"$tmp/w.log" 2>&1; then
      echo "bench: bench_tick --worst $wcase ${sopt[*]} failed:"; tail -3 "$tmp/w.log"; exit 1
    fi
    # each dump: "desc: Trigger: Client Request: tick K MODE" and "summary: IR"; "first 0.1s":
    # the worst of the case's first 100 ticks (after ctrl_init, the push, the command)
    awk '/^desc: Trigger: Client Request: tick / { k = $6; m = $7 } /^summary: / { print $2, k, m }' \
      "$tmp"/w/cg.out.* >"$tmp/w.txt"
    first=$(sort -n -k2 "$tmp/w.txt" | head -n 100 | sort -n | tail -n 1 | cut -d' ' -f1)
    sort -n "$tmp/w.txt" | awk -v c="$wcase" -v s="$wstab" -v f="$first" '
      { ir[NR] = $1; at = $2; mode = $3 }
      END { printf "  %-7s %-5s %9d %9d %11d  tick %d (%s, %.3f s), %d ticks\n", c, s, ir[int((NR + 1) / 2)], ir[NR], f, at, mode, at / 1000, NR }'
  done
done

echo
echo "== 3. wake-up latency: walkctl --clock monotonic beside cyclictest, ${SECS} s, ${RATE} Hz, SCHED_FIFO $PRIO"
period_us=$(awk -v r="$RATE" 'BEGIN { printf "%d", 1e6 / r + 0.5 }')
cyc_ok=1
if command -v cyclictest >/dev/null; then
  cyclictest -m -q -t1 -p "$PRIO" -i "$period_us" -D "${SECS}s" -h 10000 >"$tmp/cyc.txt" 2>"$tmp/cyc.err" &
  cyc_pid=$!
else
  echo "bench: cyclictest not installed (rt-tests, make deps)"; cyc_ok=0
fi
"$walkctl" --loopback --clock monotonic --scenario circle --rate "$RATE" --prio "$PRIO" \
  --duration "$SECS" --quiet --results "$tmp/ctl.json" >"$tmp/ctl.txt" 2>&1
ctl_rc=$?
[ "$cyc_ok" = 1 ] && { wait "$cyc_pid" || cyc_ok=0; }
grep -E 'rt:|latency|compute' "$tmp/ctl.txt" | sed 's/^/  /'
if [ "$ctl_rc" -ne 0 ]; then
  echo "bench: walkctl exited with $ctl_rc"; cat "$tmp/ctl.txt"; exit 1
fi
# walkctl: the results' latency object (ns)
jget() { json_get "$tmp/ctl.json" "latency.$1"; }
w50=$(jget p50_ns); w99=$(jget p99_ns); wmax=$(jget max_ns)
printf '  %-12s p50 %8.1f us   p99 %8.1f us   max %8.1f us\n' walkctl \
  "$(awk -v x="$w50" 'BEGIN{print x/1000}')" "$(awk -v x="$w99" 'BEGIN{print x/1000}')" \
  "$(awk -v x="$wmax" 'BEGIN{print x/1000}')"
if [ "$cyc_ok" = 1 ]; then
  # cyclictest -h: "UUUUUU CCCCCC" lines (count per microsecond), "# Max Latencies: M"
  read -r c50 c99 cmax < <(awk '
    /^[0-9]+[ \t]+[0-9]+/ { us = $1 + 0; n[us] = $2 + 0; tot += $2; if (us > top) top = us; next }
    /# Max Latencies/ { mx = $4 + 0 }
    /# Histogram Overflows/ { ov = $4 + 0 }
    END {
      tot += ov; p50 = -1; p99 = -1; acc = 0
      for (u = 0; u <= top; u++) { acc += n[u]; if (p50 < 0 && acc >= 0.5 * tot) p50 = u; if (p99 < 0 && acc >= 0.99 * tot) p99 = u }
      if (p99 < 0) p99 = mx; if (p50 < 0) p50 = mx
      print p50, p99, mx
    }' "$tmp/cyc.txt")
  printf '  %-12s p50 %8.1f us   p99 %8.1f us   max %8.1f us\n' cyclictest "$c50" "$c99" "$cmax"
  ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (b > 0) printf "%.2f", a / 1000 / b; else print "n/a" }'; }
  echo "  ratio walkctl / cyclictest: p50 $(ratio "$w50" "$c50")  p99 $(ratio "$w99" "$c99")  max $(ratio "$wmax" "$cmax")"
  echo "  (cyclictest resolves 1 us; walkctl's histogram 0.1 us below 100 us, 10 us above)"
else
  echo "  cyclictest did not run: $(head -1 "$tmp/cyc.err" 2>/dev/null)"
fi

echo
echo "== 4. telemetry: the same tick with and without LCM publishing (bench_tlm, ${SECS} s, SCHED_FIFO $PRIO)"
# tlm_bench_run(): alternating segments without / with walkctl's telemetry (joint states every
# tick through the ring to the publisher thread); udpm inside a private network namespace.
tlm_bench=$B/bench/bench_tlm
if [ -x "$tlm_bench" ] && [ "$(id -u)" = 0 ]; then
  ns=stride-bench-$$
  if ip netns add "$ns" && ip netns exec "$ns" ip link set lo up &&
     ip netns exec "$ns" ip route add 224.0.0.0/4 dev lo; then
    # the loop pinned to the last CPU, the telemetry threads on the others (as walkctl --cpu)
    cpu_opt=(); n_cpu=$(nproc); [ "$n_cpu" -gt 1 ] && cpu_opt=(--cpu $((n_cpu - 1)))
    ip netns exec "$ns" "$tlm_bench" --seconds "$SECS" --rate "$RATE" --prio "$PRIO" "${cpu_opt[@]}" ||
      echo "bench: bench_tlm failed"
  else
    echo "bench: cannot set up a network namespace for bench_tlm"
  fi
  ip netns del "$ns" 2>/dev/null
else
  "$tlm_bench" --seconds "$SECS" --rate "$RATE" --prio "$PRIO" --url memq:// || echo "bench: bench_tlm failed"
fi

echo
echo "== 5. simulator: simulated seconds per wall-clock second, lockstep over vcan (sil/run circle)"
# walkctl and walksim as two processes over vcan0..3: natively where the kernel has CAN, in the
# qemu VM where it does not (sil/run says which). walksim's results give its wall time and the
# time spent in dWorldStep. (The fast in-process mode is bench_sim, `make bench-sim`.)
# sil/run shows walksim's progress on descriptor 3 (STRIDE_PROGRESS_FD), stderr to the file.
simdir=$tmp/sil-circle
if BUILDDIR=$B sil/run circle --results "$simdir" >"$tmp/sil.out" 2>&1; then
  env_used=$(cat "$simdir/environment.txt" 2>/dev/null)
  awk -v env="$env_used" -v sim="$(json_get "$simdir/sim.json" duration_s)" \
      -v wall="$(json_get "$simdir/sim.json" wall_s)" -v ode="$(json_get "$simdir/sim.json" ode_share)" '
    BEGIN { printf "  %s: %.3f s simulated in %.1f s wall: x%.3f real time, ODE %.0f%% of it\n",
            env, sim, wall, sim / wall, 100 * ode }'
else
  echo "  sil/run circle failed: $(tail -2 "$tmp/sil.out" | tr '\n' ' ')"
fi

echo
echo "== 6. stack: ctrl_tick's worst depth against the stack walkctl prefaults"
# gcc's frame sizes (-fstack-usage) summed along ctrl_tick's deepest path through the core's call
# graphs (-fcallgraph-info=su, beside the core's objects); tests/bench/stack_depth.py. libm's
# functions are outside the sum (named below); tests/sil/test_stack_budget.sh is the check.
prefault=$(( $(sed -nE 's/^#define WALKCTL_PREFAULT_STACK_BYTES \((.*)\)$/\1/p' firmware/walkctl/walkctl.h | sed -E 's/([0-9]+)[uU]/\1/g') ))
if python3 tests/bench/stack_depth.py ctrl_tick "$B"/obj/firmware/core/*.ci >"$tmp/stack.txt" 2>&1; then
  worst=$(sed -n 's/^worst_bytes //p' "$tmp/stack.txt")
  printf '  ctrl_tick worst stack %d bytes, walkctl prefaults %d bytes: margin %d bytes (%.0fx)\n' \
    "$worst" "$prefault" $((prefault - worst)) "$(awk -v a="$prefault" -v b="$worst" 'BEGIN { print a / b }')"
  sed -n 's/^path /  deepest path: /p; s/^external /  not counted (C library): /p' "$tmp/stack.txt"
  # the Cortex-M4F build of the core (make cross-mcu, its call graphs beside its objects)
  if ls "$B"/mcu/*.ci >/dev/null 2>&1 && python3 tests/bench/stack_depth.py ctrl_tick "$B"/mcu/*.ci >"$tmp/stack_mcu.txt" 2>&1; then
    printf '  Cortex-M4F (arm-none-eabi-gcc -Os, make cross-mcu): ctrl_tick worst stack %d bytes\n' \
      "$(sed -n 's/^worst_bytes //p' "$tmp/stack_mcu.txt")"
    sed -n 's/^path /    deepest path: /p' "$tmp/stack_mcu.txt"
  else
    echo "  Cortex-M4F: no call graphs in $B/mcu (make cross-mcu)"
  fi
  # the same ticks measured: a painted stack, the deepest byte written (bench_tick --stack)
  if "$bench" --stack >"$tmp/stack_m.txt" 2>&1; then
    touched=$(sed -n 's/^stack_touched //p' "$tmp/stack_m.txt")
    printf '  measured: %d bytes touched by a cold start, a walk with the stabiliser, a push and a step\n' "$touched"
    printf '  command on a painted stack (bench_tick --stack; libm and the stand-in drives included):\n'
    printf '  %+d bytes against the static sum, margin %d bytes to the prefault\n' $((touched - worst)) $((prefault - touched))
  else
    echo "  bench_tick --stack failed: $(head -1 "$tmp/stack_m.txt")"
  fi
else
  echo "  ctrl_tick's stack cannot be bounded statically:"; sed 's/^/  /' "$tmp/stack.txt"
fi
