#!/usr/bin/env bash
# tests/sil/test_soak.sh — the soak's short version (make soak walks 30 minutes): the simulated
# robot in process (tests/soak/soak.c: the controller tick and the ODE robot in one process)
# walks 2 minutes of controller time on random valid and hostile operator commands, with the
# imperfections of tests/soak/typical.world, then the soak's own checks (no fall, no latched
# fault, resident memory flat, the commands', steps' and frames' counters adding up), one PASS
# or FAIL line each, passed through as they are.
#
# The command envelope: valid commands use 0.6 of each gait limit (|length| <= 0.18 m,
# |lateral| <= 0.024 m, |turn| <= 0.24 rad per step). That is what the controller walks
# today: random steps across the full limits fall within seconds, on the perfect robot too
# (e.g. six steps of -0.3 m straight back; 0.3 m forward then 0.15 m back; 0.3 m with the full
# lateral and turn). The CAN loss: 0.1% dropped and 0.1% corrupted frames on every bus, both
# ways; a joint whose reply is missing 5 ticks in a row latches damping by design: over the
# 2.2e7 joint-ticks of 30 minutes the expected latches are 2.2e7 (2 (drop + corrupt))^5, 2e-5.
# Then, that the soak can fail and replays:
#  - a 40 N s push on the torso (the world file plus one push line) is a fall the soak reports:
#    exit status 1, its "no fall" and "no latched fault" checks failing;
#  - the same seed twice gives the same commands and verdicts, line for line (--log); another
#    seed other ones;
#  - a bad option or world file: exit status 2, nothing run.
# About 12 s of CPU, the 2-minute walk 7 s of it: 12 s wall on a quiet 2-core machine, up to a
# minute on a busy one. (make soak's 30 minutes: about 90 s of CPU.)
set -u
cd "$(dirname "$0")/../.." || exit 1
S=${BUILDDIR:-build}/tests/soak
pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; }
[ -x "$S" ] || { fail "soak: $S is not built"; exit 0; }
dir=$(mktemp -d /tmp/stride-soak.XXXXXX)
trap 'rm -rf "$dir"' EXIT

# the 2-minute soak: its PASS / FAIL lines are this test's
t0=$(date +%s.%N)
"$S" --seed 1 --minutes 2 --world tests/soak/typical.world --quiet >"$dir/soak.out" 2>"$dir/soak.err"
rc=$?
t1=$(date +%s.%N)
cat "$dir/soak.out"
n_fail=$(grep -c '^FAIL: ' "$dir/soak.out")
n_pass=$(grep -c '^PASS: ' "$dir/soak.out")
if [ $rc -eq 0 ] && [ "$n_fail" -eq 0 ] && [ "$n_pass" -ge 10 ]; then
  pass "soak: 2 minutes walked, $n_pass checks passed, in $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }') s wall"
else
  fail "soak: 2 minutes" "exit $rc, $n_pass checks passed, $n_fail failed; $(tail -n 3 "$dir/soak.err" | tr '\n' ' ')"
fi

# a fall is reported: the typical world and a 40 N s push sideways at 20 s
{ cat tests/soak/typical.world; echo "push t=20 impulse=40 dir=90"; } >"$dir/push.world"
"$S" --seed 1 --minutes 1 --world "$dir/push.world" --quiet >"$dir/push.out" 2>&1
rc=$?
if [ $rc -eq 1 ] && grep -q '^FAIL: soak: no fall' "$dir/push.out" && grep -q '^FAIL: soak: no latched fault (tilt)' "$dir/push.out"; then
  pass "soak: a 40 N s push at 20 s is reported as a fall ($(grep '^FAIL: soak: no fall' "$dir/push.out" | sed 's/^FAIL: soak: no fall: //'))"
else
  fail "soak: a push" "exit $rc (want 1), $(grep -E '^(PASS|FAIL): soak: no (fall|latched)' "$dir/push.out" | tr '\n' ' ')"
fi

# the same seed replays its commands; another seed does not
"$S" --seed 7 --minutes 0.3 --quiet --log "$dir/a.log" >"$dir/a.out" 2>&1
ra=$?
"$S" --seed 7 --minutes 0.3 --quiet --log "$dir/b.log" >"$dir/b.out" 2>&1
rb=$?
"$S" --seed 8 --minutes 0.3 --quiet --log "$dir/c.log" >"$dir/c.out" 2>&1
rcc=$?
na=$(wc -l <"$dir/a.log")
if [ $ra -eq 0 ] && [ $rb -eq 0 ] && [ $rcc -eq 0 ] && [ "$na" -gt 50 ] && cmp -s "$dir/a.log" "$dir/b.log" &&
   ! cmp -s "$dir/a.log" "$dir/c.log"; then
  pass "soak: seed 7 twice: the same $na commands and verdicts; seed 8: others"
else
  fail "soak: replay" "exit $ra $rb $rcc, $na commands, same seed identical: $(cmp -s "$dir/a.log" "$dir/b.log" && echo yes || echo no), other seed differs: $(cmp -s "$dir/a.log" "$dir/c.log" && echo no || echo yes)"
fi

# bad input: exit status 2 and a message
"$S" --minutes abc >"$dir/bad1.out" 2>&1
r1=$?
echo "drive joint=all bandwidth=nope" >"$dir/bad.world"
"$S" --world "$dir/bad.world" >"$dir/bad2.out" 2>&1
r2=$?
if [ $r1 -eq 2 ] && [ $r2 -eq 2 ] && grep -q "bad value 'abc' for --minutes" "$dir/bad1.out" &&
   grep -q 'bad.world:1' "$dir/bad2.out" && ! grep -q 'walksim: scenario' "$dir/bad1.out" "$dir/bad2.out"; then
  pass "soak: a bad option and a bad world file: exit status 2, nothing run ($(head -n 1 "$dir/bad2.out"))"
else
  fail "soak: bad input" "exit $r1 and $r2 (want 2 and 2): $(cat "$dir/bad1.out" "$dir/bad2.out" | tr '\n' ' ')"
fi
