#!/usr/bin/env bash
# tests/cli/test_walkctl_bringup.sh — walkctl's bring-up options on the command line: what is
# refused (exit 2 with a one-line reason, nothing sent) and --probe / --zero on the in-memory
# loopback's stand-in drives (every drive answers there: all fine). About 1 s.
set -u
cd "$(dirname "$0")/../.." || exit 1
B=${BUILDDIR:-build}
W=$B/walkctl
pass() { echo "PASS: walkctl bring-up: $*"; }
fail() { echo "FAIL: walkctl bring-up: $*"; }
[ -x "$W" ] || { fail "$W not built"; exit 0; }
out=$(mktemp)
trap 'rm -f "$out"' EXIT

# refused: exit 2 and the reason on stderr
refuse() { # want-substring, args...
  local want=$1; shift
  "$W" "$@" > /dev/null 2> "$out"; local rc=$?
  if [ $rc = 2 ] && grep -q -- "$want" "$out"; then pass "refused: $* ($(head -c 90 "$out"))"
  else fail "$*: exit $rc, '$(head -c 200 "$out")', want 2 and '$want'"; fi
}
refuse "add --yes-set-zero" --loopback --zero l_knee
refuse "goes with --zero" --loopback --yes-set-zero
refuse "no joint named 'l_kne'" --loopback --zero l_knee,l_kne --yes-set-zero
refuse "not both" --loopback --probe --zero l_knee --yes-set-zero
refuse "run alone" --loopback --probe --lcm 'udpm://239.255.76.67:7667?ttl=0'
refuse "one of --joint, --harness" --loopback --joint l_knee --harness
refuse "tilt latch" --loopback --harness --no-imu
refuse "without feed-forward" --loopback --joint l_knee --ff gravity
refuse "own scenario" --loopback --stand --scenario circle
refuse "0..1" --loopback --harness --gain-scale 2
refuse "not both" --loopback --gain-scale 0.2 --kp-scale 1
refuse "no joint named 'knee'" --loopback --joint knee

# --probe on the loopback: twelve drives, all fine
"$W" --loopback --probe > "$out" 2>&1; rc=$?
n_ok=$(awk '$NF == "ok"' "$out" | wc -l)
if [ $rc = 0 ] && [ "$n_ok" = 12 ] && grep -q '0 of 12 drives flagged' "$out"; then
  pass "--probe --loopback: 12 drives ok, exit 0"
else
  fail "--probe --loopback: exit $rc, $n_ok ok (want 12): $(tail -n 2 "$out" | tr '\n' ' ')"
fi
"$W" --loopback --zero l_knee,r_knee --yes-set-zero > "$out" 2>&1; rc=$?
if [ $rc = 0 ] && grep -q 'zero: l_knee reads' "$out" && grep -q 'zero: r_knee reads' "$out"; then
  pass "--zero l_knee,r_knee --yes-set-zero --loopback: both read their zero offset, exit 0"
else
  fail "--zero --loopback: exit $rc: $(tail -n 3 "$out" | tr '\n' ' ')"
fi
