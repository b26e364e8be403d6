#!/usr/bin/env bash
# tests/sil/test_fuzz.sh — every fuzz target of tests/fuzz (make fuzz) for a short run: built with
# clang's libFuzzer, ASan and UBSan, started from its seeds in tests/fuzz/corpus/NAME, RUNS
# executions each (default 20000, a few seconds; make fuzz does 10 million). A target aborts on
# a crash, a sanitizer report or a broken property (tests/fuzz/README.md); the input that did it
# is kept in $(BUILDDIR)/fuzz/ and named in the FAIL line.
set -u
cd "$(dirname "$0")/../.." || exit 1
B=${BUILDDIR:-build}
RUNS=${FUZZ_SHORT_RUNS:-20000}
pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; }
names=$(ls tests/fuzz/fuzz_*.c 2>/dev/null | sed -E 's|.*/fuzz_(.*)\.c|\1|')
[ -n "$names" ] || { fail "fuzz: no targets in tests/fuzz"; exit 0; }
if ! make --no-print-directory -s BUILDDIR="$B" fuzz-build >"$B/fuzz-build.log" 2>&1; then
  fail "fuzz: the targets do not build ($B/fuzz-build.log)"; exit 0
fi
dir=$(mktemp -d /tmp/stride-fuzz.XXXXXX)
trap 'rm -rf "$dir"' EXIT
for n in $names; do
  mkdir -p "$dir/$n"
  rm -f "$B/fuzz/crash-$n-"*
  "$B/fuzz/fuzz_$n" -runs="$RUNS" -seed=1 -artifact_prefix="$B/fuzz/crash-$n-" \
    "$dir/$n" "tests/fuzz/corpus/$n" >"$dir/$n.log" 2>&1
  rc=$?
  execs=$(sed -nE 's/^Done ([0-9]+) runs.*/\1/p' "$dir/$n.log" | tail -n 1)
  crash=$(ls "$B/fuzz/crash-$n-"* 2>/dev/null | head -n 1)
  if [ $rc -eq 0 ] && [ -z "$crash" ] && [ "${execs:-0}" -ge "$RUNS" ]; then
    pass "fuzz $n: $execs execs, no finding"
  else
    why=$(grep -m 1 -E 'property failed|runtime error|ERROR: (AddressSanitizer|libFuzzer)' "$dir/$n.log")
    fail "fuzz $n: ${why:-exit $rc after ${execs:-0} execs}; input ${crash:-none kept}, wanted $RUNS execs, no finding"
  fi
done
