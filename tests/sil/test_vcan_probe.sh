#!/usr/bin/env bash
# tests/sil/test_vcan_probe.sh — walkctl --probe and --zero over vcan against the simulated
# drives (one boot of the environment sil/run picks: the VM on a kernel without CAN).
#
# Inside (`sil/run exec -- bash tests/sil/test_vcan_probe.sh --inside DIR`), twice a walksim as
# the drives (--scenario stand, no controller behind the probe: walksim steps one tick per round
# of frames), with the world file's set-up errors:
#   1. r_knee silent, l_ankle_roll a duplicate id (two drives answer), l_hip_pitch zeroed 1.2 rad
#      off (reads 0.79 rad, past its 0.6 limit), r_ankle_pitch replying on 0x3E8:
#      walkctl --probe flags exactly these four (exit 3);
#      walkctl --zero l_hip_pitch --yes-set-zero is refused (exit 3): not every drive answered;
#   2. only l_hip_pitch zeroed off: --zero l_hip_pitch --yes-set-zero sets it (exit 0; it then
#      reads its table zero offset, 0), and a second --probe finds everything fine (exit 0).
# Outside: the checks on what each step printed and its exit status. Prints PASS:/FAIL: lines.
set -u
cd "$(dirname "$0")/../.." || exit 1
B=${BUILDDIR:-build}
CAN=vcan0,vcan1,vcan2,vcan3

# ---- inside the environment ----------------------------------------------------------------
if [ "${1:-}" = --inside ]; then
  d=$2
  ws_pid=
  start_ws() { # world file
    "$B/walksim" --can "$CAN" --scenario stand --world "$1" --no-progress --idle-s 3 \
      --results "$d/sim-$(basename "$1" .wf).json" > "$d/walksim-$(basename "$1" .wf).log" 2>&1 &
    ws_pid=$!
    candump -n 1 -T 10000 "vcan0,080:7FF" > /dev/null 2>&1 || echo "no SYNC from walksim" >> "$d/inner.err"
  }
  stop_ws() { # walksim ends on its own 3 s after the last frame (--idle-s), its results written
    local i
    for i in $(seq 100); do kill -0 "$ws_pid" 2>/dev/null || break; sleep 0.2; done
    kill -TERM "$ws_pid" 2>/dev/null; wait "$ws_pid" 2>/dev/null
  }
  step() { # name, walkctl args...
    local n=$1; shift
    "$B/walkctl" --can "$CAN" "$@" > "$d/$n.out" 2>&1
    echo $? > "$d/$n.rc"
  }
  printf 'drive joint=r_knee silent=0\ndrive joint=l_ankle_roll duplicate=1\n' > "$d/faults.wf"
  printf 'drive joint=l_hip_pitch zero=-1.2\ndrive joint=r_ankle_pitch reply_id=1000\n' >> "$d/faults.wf"
  printf 'drive joint=l_hip_pitch zero=-1.2\n' > "$d/offset.wf"
  t0=$SECONDS
  start_ws "$d/faults.wf"
  step probe1 --probe
  step zero_refused --zero l_hip_pitch --yes-set-zero
  stop_ws
  start_ws "$d/offset.wf"
  step zero --zero l_hip_pitch --yes-set-zero
  step probe2 --probe
  stop_ws
  echo $((SECONDS - t0)) > "$d/inner.s"
  exit 0
fi

# ---- outside -------------------------------------------------------------------------------
pass() { echo "PASS: vcan-probe: $*"; }
fail() { echo "FAIL: vcan-probe: $*"; }
[ -x "$B/walksim" ] && [ -x "$B/walkctl" ] || { fail "walksim / walkctl not built"; exit 0; }
d=$(mktemp -d /tmp/stride-vcan-probe.XXXXXX)
trap 'rm -rf "$d"' EXIT
t0=$SECONDS
BUILDDIR=$B sil/run exec --results "$d" --timeout "${SIL_TIMEOUT:-300}" -- \
  bash tests/sil/test_vcan_probe.sh --inside "$d" > "$d/run.out" 2>&1
rc=$?
wall=$((SECONDS - t0))
env=$(sed -nE 's/^sil\/run: environment: ([a-z]+).*/\1/p' "$d/run.out" | head -n 1)
if [ $rc -ne 0 ] || [ ! -s "$d/probe2.rc" ]; then
  fail "sil/run exec: exit $rc after $wall s: $(tail -n 5 "$d/run.out" "$d/inner.err" 2>/dev/null | tr '\n' ' ')"
  exit 0
fi
pass "one boot ($env): $wall s in all, $(cat "$d/inner.s") s for the four walkctl runs inside"
rcof() { cat "$d/$1.rc"; }
# the status column of joint J in a probe's table
status() { awk -v j="$2" '$1 == j { s = ""; for (i = 12; i <= NF; i++) s = s (s ? " " : "") $i; print s }' "$d/$1.out" | tail -n 1; }

# 1. the faults, each flagged with its reason, the other eight ok
ok=1; why=
for j in r_knee:silent l_ankle_roll:"duplicate id (2 replies to one query)" \
         l_hip_pitch:"out of limits" r_ankle_pitch:"silent, wrong reply id (answers on 0x3E8)"; do
  n=${j%%:*}; want=${j#*:}; got=$(status probe1 "$n")
  case "$got" in "$want"*) ;; *) ok=0; why="$why $n: '$got' (want '$want');" ;; esac
done
n_ok=$(awk '$NF == "ok"' "$d/probe1.out" | wc -l)
if [ "$ok" = 1 ] && [ "$n_ok" = 8 ] && [ "$(rcof probe1)" = 3 ] && grep -q '4 of 12 drives flagged' "$d/probe1.out"; then
  pass "--probe flags the silent r_knee, the duplicate l_ankle_roll, l_hip_pitch $(status probe1 l_hip_pitch | sed 's/out of limits //'), r_ankle_pitch on 0x3E8; the other 8 ok; exit 3"
else
  fail "--probe: exit $(rcof probe1), $n_ok joints ok (want 8);$why $(tail -n 1 "$d/probe1.out")"
fi
# 2. zero refused while a drive does not answer
zr=$(grep 'zero refused:' "$d/zero_refused.out" | head -n 1)
if [ "$(rcof zero_refused)" = 3 ] && [[ "$zr" == *"l_ankle_roll (duplicate id"*"r_knee (silent)"*"r_ankle_pitch (silent, wrong reply id"* ]] &&
   [[ "$zr" != *l_hip_pitch* ]] && ! grep -q 'zero: done' "$d/zero_refused.out"; then
  pass "--zero refused, naming the three drives that did not answer cleanly (not the one out of limits), nothing sent; exit 3"
else
  fail "--zero with a silent drive: exit $(rcof zero_refused), '$zr'"
fi
# 3. zero set, then everything fine
if [ "$(rcof zero)" = 0 ] && grep -q 'zero: l_hip_pitch reads' "$d/zero.out"; then
  pass "--zero l_hip_pitch --yes-set-zero: $(sed -n 's/^walkctl: zero: l_hip_pitch reads //p' "$d/zero.out") (before: $(awk '$1 == "l_hip_pitch" { print $5 }' "$d/zero.out" | head -n 1) rad, out of limits); exit 0"
else
  fail "--zero: exit $(rcof zero), $(grep walkctl: "$d/zero.out" | tail -n 2 | tr '\n' ' ')"
fi
if [ "$(rcof probe2)" = 0 ] && grep -q '0 of 12 drives flagged' "$d/probe2.out"; then
  pass "--probe after the zero: every drive ok, l_hip_pitch at $(awk '$1 == "l_hip_pitch" { print $5 }' "$d/probe2.out") rad (the drive keeps its new zero); exit 0"
else
  fail "--probe after the zero: exit $(rcof probe2), $(tail -n 1 "$d/probe2.out")"
fi
