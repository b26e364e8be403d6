#!/usr/bin/env bash
# tests/sil/test_sil_run_doubles.sh — sil/run's scenario plumbing, with test doubles in place of
# walksim and walkctl (tests/sil/doubles: bash + can-utils, a cut-down lockstep). One run of
# `sil/run fakescen --lcm-log --candump` in the environment the runner picks, into a results
# directory outside the repo; checks the files it must leave, the summary copy, the walkctl extra
# arguments, the candump logs (SYNC on bus 0 only, each bus's own ids), the LCM log, and
# walksim's progress lines relayed out of the environment (the runner's terminal form forced with
# STRIDE_PROGRESS=tty: one line rewritten in place) and kept out of walksim.log.
set -u
cd "$(dirname "$0")/../.." || exit 1
. tests/sil/json_get.sh
pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; }

dir=$(mktemp -d /tmp/stride-doubles.XXXXXX)
trap 'rm -rf "$dir"' EXIT
STRIDE_WALKSIM=tests/sil/doubles/fake_walksim STRIDE_WALKCTL=tests/sil/doubles/fake_walkctl STRIDE_PROGRESS=tty \
  sil/run fakescen --results "$dir" --lcm-log --candump --timeout 240 --fake-extra 7 2> "$dir/.runner.err"
rc=$?
sed 's/^/  | /' "$dir/.runner.err"
[ "$rc" -eq 0 ] && pass "doubles: sil/run fakescen exits 0 when both programs do" \
                || fail "doubles: sil/run fakescen exited $rc"

for f in sim.json ctl.json walksim.log walkctl.log summary.txt environment.txt run.lcmlog \
         candump-vcan0.log candump-vcan1.log candump-vcan2.log candump-vcan3.log; do
  [ -s "$dir/$f" ] || missing="${missing:-} $f"
done
[ -z "${missing:-}" ] && pass "doubles: every results file is there and non-empty" \
                      || fail "doubles: missing or empty:$missing"

[ "$(json_get "$dir/sim.json" double) $(json_get "$dir/sim.json" scenario)" = "fake_walksim fakescen" ] &&
[ "$(json_get "$dir/ctl.json" double) $(json_get "$dir/ctl.json" scenario)" = "fake_walkctl fakescen" ] \
  && pass "doubles: sim.json and ctl.json were written by walksim and walkctl for the scenario" \
  || fail "doubles: sim.json/ctl.json: $(cat "$dir/sim.json" "$dir/ctl.json" 2>/dev/null | tr '\n' ' ')"

[ "$(json_get "$dir/ctl.json" lcm)" = "udpm://239.255.76.67:7667?ttl=0" ] &&
[ "$(json_get "$dir/ctl.json" extra)" = "--fake-extra 7" ] \
  && pass "doubles: walkctl got the extra arguments (--fake-extra 7) and, for --lcm-log, LCM's default URL" \
  || fail "doubles: walkctl's extra arguments: '$(json_get "$dir/ctl.json" extra)', LCM URL '$(json_get "$dir/ctl.json" lcm)'"

sum=$(cat "$dir/summary.txt" 2>/dev/null)
last=$(grep '^fake_walksim: scenario' "$dir/walksim.log" 2>/dev/null | tail -n 1)
if [[ "$sum" =~ ^fake_walksim:\ scenario\ fakescen\ ticks\ 5\ frames\ [0-9]+\ misses\ 0$ ]] && [ "$sum" = "$last" ]; then
  pass "doubles: summary.txt is walksim's summary line ($sum), no lockstep miss"
else fail "doubles: summary.txt '$sum', walksim's line '$last'"; fi

grep -q 'waiting for the controller' "$dir/walksim.log" 2>/dev/null && grep -q 'SYNCs answered' "$dir/walkctl.log" 2>/dev/null \
  && pass "doubles: walksim.log holds walksim's stderr and stdout, walkctl.log walkctl's" \
  || fail "doubles: logs lack the programs' output"

# candump -L lines: "(time) vcanN ID#DATA"
count() { awk -v id="$2" '{split($3, a, "#"); if (a[1] == id) n++} END {print n + 0}' "$dir/$1" 2>/dev/null; }
s0=$(count candump-vcan0.log 080) c0=$(count candump-vcan0.log 001) r0=$(count candump-vcan0.log 101)
s1=$(count candump-vcan1.log 080) c1=$(count candump-vcan1.log 004) r1=$(count candump-vcan1.log 104)
c3=$(count candump-vcan3.log 00A) r3=$(count candump-vcan3.log 10A) x3=$(count candump-vcan3.log 001)
if [ "$s0" -ge 6 ] && [ "$c0" -ge 6 ] && [ "$r0" -eq 5 ] && [ "$s1" -eq 0 ] && [ "$c1" -ge 6 ] && [ "$r1" -eq 5 ] \
   && [ "$c3" -ge 6 ] && [ "$r3" -eq 5 ] && [ "$x3" -eq 0 ]; then
  pass "doubles: --candump recorded each bus: SYNC on vcan0 only ($s0), commands and replies on their own bus"
else
  fail "doubles: candump logs: vcan0 sync $s0 cmd $c0 reply $r0; vcan1 sync $s1 cmd $c1 reply $r1; vcan3 cmd $c3 reply $r3 foreign $x3"
fi

grep -aq 'STRIDE_FAKE_WALKSIM' "$dir/run.lcmlog" 2>/dev/null && grep -aq 'fake-fakescen' "$dir/run.lcmlog" \
  && pass "doubles: --lcm-log recorded walksim's LCM message in run.lcmlog" \
  || fail "doubles: run.lcmlog ($(stat -c %s "$dir/run.lcmlog" 2>/dev/null || echo no) bytes) lacks the STRIDE_FAKE_WALKSIM event"

env=$(sed -nE 's/^sil\/run: environment: ([a-z]+).*/\1/p' "$dir/.runner.err" | head -n 1)
if [ -n "$env" ] && grep -q "^$env " "$dir/environment.txt" 2>/dev/null; then
  pass "doubles: environment.txt names the environment ($(cat "$dir/environment.txt"))"
else fail "doubles: runner said '${env:-nothing}', environment.txt '$(cat "$dir/environment.txt" 2>/dev/null)'"; fi

# progress: "\rwalksim: progress K / 5 ticks\033[K" for each tick, the line ended before the
# runner's next line; none of it in walksim.log
cr=$(printf '\r') esc=$(printf '\033')
reports=$(grep -o "${cr}walksim: progress [0-9]* / 5 ticks${esc}\[K" "$dir/.runner.err" 2>/dev/null | wc -l)
if [ "$reports" -eq 5 ] && grep -q "${cr}walksim: progress 5 / 5 ticks${esc}\[K$" "$dir/.runner.err" &&
   ! grep -q 'walksim: progress' "$dir/walksim.log"; then
  pass "doubles: walksim's 5 progress reports reached the runner's stderr as one line rewritten in place, none in walksim.log"
else
  fail "doubles: progress: $reports of 5 in-place reports on the runner's stderr, $(grep -c 'walksim: progress' "$dir/walksim.log" 2>/dev/null) in walksim.log (want 0)"
fi
