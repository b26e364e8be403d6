#!/usr/bin/env bash
# tests/sil/test_vcan_suites.sh — run every Check suite in $BUILDDIR/tests/vcan/ (the SocketCAN
# backend suites, which need real vcan0..vcan3) through `sil/run exec`, in one boot of the
# environment. Each suite's own output, with its Check summary line ("Checks: C, Failures: F,
# Errors: E"), passes through for tests/run to count. Prints FAIL when there is no suite to run,
# when a suite exits non-zero without a failing check (a crash), prints no summary, or when the
# environment cannot be set up. The Makefile lists this script only when such suites exist.
set -u
cd "$(dirname "$0")/../.." || exit 1
BUILDDIR=${BUILDDIR:-build}
export BUILDDIR

# ---- inside the environment: run the suites, mark each one's start and exit status ---------
if [ "${1:-}" = --inside ]; then
  shift
  for t in "$@"; do
    echo "=== vcan suite $t"
    "$t"
    echo "vcan-suite-status $t $?"
  done
  exit 0
fi

# ---- on the host --------------------------------------------------------------------------
suites=()
for f in "$BUILDDIR"/tests/vcan/test_*; do
  [ -f "$f" ] && [ -x "$f" ] && suites+=("$f")
done
if [ ${#suites[@]} -eq 0 ]; then
  echo "FAIL: vcan_suites: no Check suite in $BUILDDIR/tests/vcan/ (build them: make BUILDDIR=$BUILDDIR all)"
  exit 1
fi

out=$(mktemp)
trap 'rm -f "$out"' EXIT
sil/run exec --timeout 900 -- bash tests/sil/test_vcan_suites.sh --inside "${suites[@]}" 2>&1 | tee "$out"
rc=${PIPESTATUS[0]}
if [ "$rc" -ne 0 ]; then
  echo "FAIL: vcan_suites: sil/run exec failed with status $rc (see the runner's message above)"
  exit 1
fi

env=$(sed -nE 's/^sil\/run: environment: ([a-z]+).*/\1/p' "$out" | head -n 1)
bad=0
for t in "${suites[@]}"; do
  # The summary line between this suite's start marker and its status line.
  block=$(awk -v t="$t" '$0 == "=== vcan suite " t {on = 1; next}
                          on && $1 == "vcan-suite-status" && $2 == t {print "status " $3; exit}
                          on {print}' "$out")
  st=$(printf '%s\n' "$block" | sed -nE 's/^status ([0-9]+)$/\1/p')
  summary=$(printf '%s\n' "$block" | grep -E 'Checks: [0-9]+, Failures: [0-9]+, Errors: [0-9]+' | tail -n 1)
  if [ -z "$st" ]; then
    echo "FAIL: vcan_suites: $t did not finish in the ${env:-?} environment"; bad=1
  elif [ -z "$summary" ]; then
    echo "FAIL: vcan_suites: $t printed no Check summary (exit status $st)"; bad=1
  elif [ "$st" -ne 0 ] && [[ "$summary" =~ Failures:\ 0,\ Errors:\ 0 ]]; then
    echo "FAIL: vcan_suites: $t exited with status $st although its checks passed"; bad=1
  fi
done
echo "vcan_suites: ${#suites[@]} suite(s) run in the ${env:-unknown} environment"
exit $bad
