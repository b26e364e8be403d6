#!/usr/bin/env bash
# tests/sil/test_vm_vcan.sh — vcan works in the environment sil/run picks (the VM on a kernel
# without CAN, a network namespace on one with it).
#
# One boot: `sil/run exec -- bash tests/sil/test_vm_vcan.sh --probe` runs the probe below inside
# the environment; the probe exits 3 on purpose so the runner's exit status can be checked.
# Inside the VM the probe also runs sil/run's native path (the guest kernel has CAN) and reports
# its result, so both environments are exercised here. Prints PASS:/FAIL: lines, and INFO: lines
# with the measured costs.
set -u
cd "$(dirname "$0")/../.." || exit 1

# ---- inside the environment ---------------------------------------------------------------
probe() {
  local d; d=$(mktemp -d /tmp/stride-probe.XXXXXX)
  echo "PROBE env=${STRIDE_SIL_ENV:-none} cwd=$(pwd)"
  echo "PROBE links=$(ip -br link 2>/dev/null | awk '{print $1}' | sort | tr '\n' ' ')"
  candump -L vcan0 > "$d/c0" 2>&1 & local p0=$!
  candump -L vcan1 > "$d/c1" 2>&1 & local p1=$!
  sleep 1
  cansend vcan0 123#DEADBEEF
  sleep 0.5
  local n1_before; n1_before=$(grep -c . "$d/c1")
  cansend vcan1 456#01     # vcan1's listener was running: it must see exactly this frame
  sleep 0.5
  kill -INT $p0 $p1; wait $p0 $p1 2>/dev/null
  echo "PROBE vcan0: $(tr '\n' '|' < "$d/c0")"
  echo "PROBE vcan1-before: $n1_before"
  echo "PROBE vcan1: $(tr '\n' '|' < "$d/c1")"

  # Cost of one cansend (a whole process) and of one frame (cangen's send loop).
  local i t0 t1 n=20
  t0=$(date +%s%N)
  for ((i = 0; i < n; i++)); do cansend vcan2 7FF#0011223344556677; done
  t1=$(date +%s%N)
  echo "PROBE cansend_us=$(( (t1 - t0) / n / 1000 ))"
  t0=$(date +%s%N); cangen vcan3 -g 0 -n 1 -I 7FF -L 8 -D 0011223344556677; t1=$(date +%s%N)
  local one=$((t1 - t0))
  t0=$(date +%s%N); cangen vcan3 -g 0 -n 20001 -I 7FF -L 8 -D 0011223344556677 -p 10; t1=$(date +%s%N)
  echo "PROBE frame_ns=$(( (t1 - t0 - one) / 20000 ))"
  rm -rf "$d"
  if [ "${STRIDE_SIL_ENV:-}" = vm ] && [ "${1:-}" != --nested ]; then
    sil/run exec --env native --timeout 120 -- bash tests/sil/test_vm_vcan.sh --probe --nested 2>&1 \
      | sed 's/^/NATIVE /'
    echo "PROBE native-status=${PIPESTATUS[0]}"
  fi
  exit 3
}
if [ "${1:-}" = --probe ]; then shift; probe "$@"; fi

# ---- on the host --------------------------------------------------------------------------
out=$(mktemp) err=$(mktemp)
trap 'rm -f "$out" "$err"' EXIT
t0=$(date +%s%N)
sil/run exec --timeout 300 -- bash tests/sil/test_vm_vcan.sh --probe > "$out" 2> "$err"
rc=$?
t1=$(date +%s%N)
sed 's/^/  | /' "$out" "$err"

pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; }

env=$(sed -nE 's/^sil\/run: environment: ([a-z]+).*/\1/p' "$err" | head -n 1)
inner=$(sed -nE 's/^PROBE env=([a-z]+).*/\1/p' "$out" | head -n 1)
if [ -n "$env" ] && [ "$env" = "$inner" ]; then pass "vm_vcan: the runner names its environment ($env), and the job sees the same"
else fail "vm_vcan: environment named '${env:-nothing}' by the runner, '${inner:-nothing}' inside"; fi

if [ "$rc" -eq 3 ]; then pass "vm_vcan: the job's exit status (3) comes back from sil/run exec"
else fail "vm_vcan: sil/run exec returned $rc, the job exited 3"; fi

links=$(sed -nE 's/^PROBE links=//p' "$out")
missing=""
for v in vcan0 vcan1 vcan2 vcan3; do [[ " $links " == *" $v "* ]] || missing="$missing $v"; done
if [ -n "$links" ] && [ -z "$missing" ]; then pass "vm_vcan: vcan0..vcan3 exist in the environment"
else fail "vm_vcan: missing interfaces:${missing:- (no link list)}"; fi

check_bus() { # prefix label
  local p=$1 l=$2 c0 c1 before
  c0=$(sed -nE "s/^${p}PROBE vcan0: //p" "$out")
  c1=$(sed -nE "s/^${p}PROBE vcan1: //p" "$out")
  before=$(sed -nE "s/^${p}PROBE vcan1-before: //p" "$out")
  if [[ "$c0" =~ ^\([0-9.]+\)\ vcan0\ 123#DEADBEEF\|$ ]]; then pass "vm_vcan$l: cansend vcan0 123#DEADBEEF is seen by candump on vcan0 (once)"
  else fail "vm_vcan$l: candump vcan0 saw '${c0:-nothing}'"; fi
  if [ "$before" = 0 ] && [[ "$c1" =~ ^\([0-9.]+\)\ vcan1\ 456#01\|$ ]]; then
    pass "vm_vcan$l: nothing of vcan0 shows on vcan1 (whose candump saw its own 456#01)"
  else fail "vm_vcan$l: vcan1 saw ${before:-?} frames before its own, then '${c1:-nothing}'"; fi
}
check_bus "" ""
if [ "$env" = vm ]; then
  nst=$(sed -nE 's/^PROBE native-status=//p' "$out")
  nenv=$(sed -nE 's/^NATIVE sil\/run: environment: ([a-z]+).*/\1/p' "$out")
  if [ "$nenv" = native ] && [ "$nst" = 3 ]; then
    pass "vm_vcan: inside the VM, sil/run exec --env native makes a network namespace with vcan (exit status 3 back)"
  else fail "vm_vcan: sil/run --env native inside the VM: environment '${nenv:-none}', status ${nst:-none}"; fi
  check_bus "NATIVE " " (native, in the VM)"
fi

echo "INFO: $env: sil/run exec round trip $(( (t1 - t0) / 1000000 )) ms"
sed -nE 's/^sil\/run: vm: (.*)/INFO: vm: \1/p' "$err"
sed -nE 's/^(NATIVE )?PROBE (cansend_us|frame_ns)=(.*)/INFO: \1\2 = \3/p' "$out"
