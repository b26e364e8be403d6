#!/usr/bin/env bash
# tests/sil/test_stack_budget.sh — ctrl_tick's worst stack depth against the stack walkctl
# prefaults before it goes real-time (WALKCTL_PREFAULT_STACK_BYTES, firmware/walkctl/walkctl.h).
# The depth is the sum of gcc's frame sizes (-fstack-usage) along ctrl_tick's deepest call path
# through the core's call graphs (-fcallgraph-info=su, the .ci files beside the core's objects;
# tests/bench/stack_depth.py). A call through a function pointer, recursion or an unbounded
# frame fails the test: a static sum could not bound the stack. The C library's functions
# (libm) are outside the sum; a margin of at least STACK_MARGIN_BYTES (default 16384) beyond the
# depth is asked for them and for walkctl's own loop frames. The ticks' stack is also measured
# (bench_tick --stack, a painted stack): it must not exceed the static sum by more than libm's
# share. Cost: about a second.
set -u
cd "$(dirname "$0")/../.." || exit 1
B=${BUILDDIR:-build}
MARGIN=${STACK_MARGIN_BYTES:-16384}
pass() { echo "PASS: stack budget: $*"; }
fail() { echo "FAIL: stack budget: $*"; }
ci=$(ls "$B"/obj/firmware/core/*.ci 2>/dev/null)
n_src=$(ls firmware/core/*.c | wc -l)
n_ci=$(printf '%s\n' $ci | grep -c '\.ci$')
if [ "$n_ci" -ne "$n_src" ]; then
  fail "call graphs of $n_ci of the $n_src core sources in $B/obj/firmware/core (make all: the core rule writes them), wanted all"
  exit 0
fi
def=$(sed -nE 's/^#define WALKCTL_PREFAULT_STACK_BYTES \((.*)\)$/\1/p' firmware/walkctl/walkctl.h)
expr=$(printf '%s' "$def" | sed -E 's/([0-9]+)[uU]/\1/g')
if ! printf '%s' "$expr" | grep -qE '^[0-9 *+]+$'; then
  fail "WALKCTL_PREFAULT_STACK_BYTES in firmware/walkctl/walkctl.h is '$def', wanted a product of integers"
  exit 0
fi
prefault=$((expr))
out=$(python3 tests/bench/stack_depth.py ctrl_tick $ci 2>&1)
rc=$?
worst=$(printf '%s\n' "$out" | sed -n 's/^worst_bytes //p')
if [ $rc -ne 0 ] || [ -z "$worst" ]; then
  fail "ctrl_tick's depth cannot be bounded: $(printf '%s\n' "$out" | grep -E '^unbounded|stack_depth' | tr '\n' ';'), wanted a static call graph"
  exit 0
fi
pass "ctrl_tick's call graph is static: no recursion, no call through a pointer but the listed one (stack_depth.py INDIRECT), bounded frames ($(printf '%s\n' "$out" | sed -n 's/^path //p'))"
# the same ticks measured (bench_tick --stack: a painted stack, the deepest byte written): the
# static sum must not miss more than libm's and the stand-in drives' frames (LIBM_BYTES)
LIBM=${LIBM_BYTES:-2048}
if [ -x "$B/bench/bench_tick" ] && m=$("$B/bench/bench_tick" --stack 2>&1); then
  touched=$(printf '%s\n' "$m" | sed -n 's/^stack_touched //p')
  if [ -n "$touched" ] && [ "$touched" -le $((worst + LIBM)) ]; then
    pass "the ticks touch $touched bytes of stack, measured (the static sum $worst + $LIBM for libm and the stand-in drives)"
  else
    fail "the ticks touch ${touched:-?} bytes of stack, measured, wanted at most the static sum $worst + $LIBM"
  fi
else
  fail "bench_tick --stack did not run ($B/bench/bench_tick: make all): ${m:-not built}"
fi
if [ $((worst + MARGIN)) -le "$prefault" ]; then
  pass "ctrl_tick's worst depth $worst bytes + margin $MARGIN within the $prefault bytes walkctl prefaults ($((prefault - worst)) to spare)"
else
  fail "ctrl_tick's worst depth $worst bytes + margin $MARGIN exceeds the $prefault bytes walkctl prefaults, wanted at most $prefault"
fi
