#!/usr/bin/env bash
# tests/sil/test_sil_run_failures.sh — sil/run reports failures instead of hanging or passing.
# Two runs (two boots in the VM):
#  1. a scenario whose controller never talks (walkctl replaced by /bin/true, walksim by the
#     test double tests/sil/doubles/fake_walksim, which then waits for ever): the scenario
#     timeout stops walksim, sil/run exits 124 and says ctl.json is missing;
#  2. a guest that does not finish (exec -- sleep 600 with a 600 s job timeout) and a host-side
#     limit of 25 s (STRIDE_VM_HOST_TIMEOUT): the host kills qemu and says so, exit 124. In a
#     network namespace (kernel with CAN) there is no guest: the job's own timeout is checked.
set -u
cd "$(dirname "$0")/../.." || exit 1
pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; }

dir=$(mktemp -d /tmp/stride-failures.XXXXXX)
trap 'rm -rf "$dir"' EXIT
t0=$SECONDS
STRIDE_WALKSIM=tests/sil/doubles/fake_walksim STRIDE_WALKCTL=/bin/true \
  sil/run silent --results "$dir" --timeout 15 2> "$dir/.err"
rc=$?
sed 's/^/  | /' "$dir/.err"
if [ "$rc" -eq 124 ] && grep -q 'scenario timeout after 15 s' "$dir/.err" && grep -q "missing $dir/ctl.json" "$dir/.err"; then
  pass "failures: a silent controller ends in the scenario timeout (exit 124, ctl.json reported missing) after $((SECONDS - t0)) s"
else
  fail "failures: silent controller: exit $rc, messages: $(grep -E 'timeout|missing' "$dir/.err" | tr '\n' ' ')"
fi
[ -s "$dir/walksim.log" ] && grep -q 'waiting for the controller' "$dir/walksim.log" \
  && pass "failures: walksim.log is kept after the timeout" \
  || fail "failures: no walksim.log after the timeout"

t0=$SECONDS
STRIDE_VM_HOST_TIMEOUT=25 sil/run exec --timeout 600 -- sleep 600 2> "$dir/.err2"
rc=$?
el=$((SECONDS - t0))
sed 's/^/  | /' "$dir/.err2"
env=$(sed -nE 's/^sil\/run: environment: ([a-z]+).*/\1/p' "$dir/.err2" | head -n 1)
if [ "$env" = vm ]; then
  if [ "$rc" -eq 124 ] && grep -q 'VM hung: no job status after 25 s' "$dir/.err2" && [ "$el" -lt 60 ]; then
    pass "failures: a guest that never finishes is killed by the host after 25 s and reported (exit 124, ${el} s)"
  else fail "failures: unfinished guest: exit $rc after $el s: $(grep 'sil/run' "$dir/.err2" | tail -n 2 | tr '\n' ' ')"; fi
else
  sil/run exec --timeout 3 -- sleep 600 2> "$dir/.err3"; rc=$?
  [ "$rc" -eq 124 ] && pass "failures: ($env) a job past its timeout is stopped, exit 124" \
                    || fail "failures: ($env) job past its timeout: exit $rc"
fi
