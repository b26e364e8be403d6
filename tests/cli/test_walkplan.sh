#!/usr/bin/env bash
# tests/cli/test_walkplan.sh — the walkplan command line: --help, the scenarios, the CSV, the
# summary (closure error of the circle under 1 cm), and every kind of bad input turned into a
# one-line message with a non-zero exit. Prints PASS: / FAIL: lines for tests/run.
set -u
cd "$(dirname "$0")/../.." || exit 1
BUILDDIR=${BUILDDIR:-build}
WP=$BUILDDIR/walkplan
if [ ! -x "$WP" ]; then
  echo "FAIL: walkplan: $WP not built (make BUILDDIR=$BUILDDIR $WP)"
  exit 1
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

pass() { echo "PASS: walkplan: $1"; }
fail() { echo "FAIL: walkplan: $1: $2"; }

# --help names every option and exits 0
if out=$("$WP" --help) && for o in --scenario --steps --rate --output --z-c --t-single --t-double \
    "--a" "--b" --lift --footholds --axes straight circle stop-and-go stand; do
    grep -q -- "$o" <<<"$out" || exit 1; done; then
  pass "--help lists the options and scenarios"
else
  fail "--help" "missing an option or a non-zero exit"
fi

# the circle: CSV header and rows, closure error and ZMP margin in the summary
if "$WP" --scenario circle -o "$tmp/c.csv" --footholds "$tmp/h.txt" 2>"$tmp/c.err"; then
  hdr=$(head -1 "$tmp/c.csv")
  rows=$(($(wc -l <"$tmp/c.csv") - 1))
  closure=$(sed -nE 's/.*closure error: footholds ([0-9.]+) m.*COM at rest ([0-9.]+) m.*/\1 \2/p' "$tmp/c.err")
  margin=$(sed -nE 's/.*worst ZMP margin (-?[0-9.]+) m.*/\1/p' "$tmp/c.err")
  if [[ $hdr == t_s,com_x_m,com_y_m,* ]] && grep -q zmp_x_m <<<"$hdr" && grep -q body_yaw_rad <<<"$hdr" &&
     grep -q lf_x_m <<<"$hdr" && grep -q sw_z_m <<<"$hdr" && [ "$rows" -gt 10000 ]; then
    pass "circle CSV: header and $rows rows"
  else
    fail "circle CSV" "header '$hdr', $rows rows"
  fi
  if [ -n "$closure" ] && awk -v f="${closure% *}" -v c="${closure#* }" 'BEGIN{exit !(f < 0.01 && c < 0.01)}'; then
    pass "circle closure error (footholds, COM) $closure m, under 1 cm"
  else
    fail "circle closure" "summary: $(cat "$tmp/c.err")"
  fi
  if [ -n "$margin" ] && awk -v m="$margin" 'BEGIN{exit !(m > 0)}'; then
    pass "circle worst ZMP margin $margin m, inside the support polygon"
  else
    fail "circle ZMP margin" "summary: $(cat "$tmp/c.err")"
  fi
  nrect=$(grep -c '^$' "$tmp/h.txt")
  if [ "$nrect" -ge 46 ]; then pass "footholds file: $((nrect / 2)) foot rectangles"; else fail "footholds file" "$nrect blank lines"; fi
else
  fail "circle" "exit $?: $(cat "$tmp/c.err")"
fi

# the same footholds whatever the rate
"$WP" --scenario stop-and-go --rate 200 -q -o /dev/null --footholds "$tmp/h200.txt"
"$WP" --scenario stop-and-go --rate 1000 -q -o /dev/null --footholds "$tmp/h1000.txt"
if cmp -s "$tmp/h200.txt" "$tmp/h1000.txt" && [ -s "$tmp/h200.txt" ]; then
  pass "stop-and-go footholds identical at 200 Hz and 1 kHz"
else
  fail "rate independence" "footholds differ between 200 Hz and 1 kHz"
fi

# every scenario runs and ends at rest
for s in stand straight stop-and-go stairs slope; do
  if "$WP" --scenario "$s" -o "$tmp/$s.csv" 2>"$tmp/$s.err" &&
     awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "walking") w = i } END { exit !(w && $w == 0) }' "$tmp/$s.csv"; then
    pass "scenario $s runs and ends at rest"
  else
    fail "scenario $s" "$(cat "$tmp/$s.err")"
  fi
done

# a step file on stdout
printf '# three steps\nt_single_s 0.45\n0.2 0 0\n0.2 0 0.1\n0.1 0 0\n' >"$tmp/ok.steps"
if "$WP" --steps "$tmp/ok.steps" --rate 500 >"$tmp/ok.csv" 2>"$tmp/ok.err" && head -1 "$tmp/ok.csv" | grep -q '^t_s,' &&
   grep -q "3 steps" "$tmp/ok.err"; then
  pass "--steps FILE to stdout"
else
  fail "--steps FILE" "$(cat "$tmp/ok.err")"
fi

# bad input: a one-line message on stderr, a non-zero exit, no CSV rows
bad() {
  local what=$1; shift
  "$WP" -o "$tmp/bad.csv" "$@" >"$tmp/bad.out" 2>"$tmp/bad.err"
  local rc=$? lines
  lines=$(wc -l <"$tmp/bad.err")
  if [ "$rc" -ne 0 ] && [ "$lines" -eq 1 ] && grep -q '^walkplan: ' "$tmp/bad.err"; then
    pass "rejects $what ($(cat "$tmp/bad.err"))"
  else
    fail "rejects $what" "exit $rc, $lines lines: $(cat "$tmp/bad.err")"
  fi
}
bad "z_c NaN" --z-c nan
bad "z_c 0" --z-c 0
bad "z_c negative" --z-c -0.5
bad "infinite T_s" --t-single inf
bad "zero T_s" --t-single 0
bad "negative T_dbl" --t-double -0.1
bad "a = 0" --a 0
bad "negative b" --b -1
bad "negative lift" --lift -0.01
bad "a non-number" --rate fast
bad "rate 0" --rate 0
bad "an unknown scenario" --scenario moonwalk
bad "an unknown option" --jump
bad "a missing value" --scenario
bad "a missing steps file" --steps "$tmp/none.steps"
printf '0.2 0 0\nnan 0 0\n' >"$tmp/nan.steps";        bad "a NaN step" --steps "$tmp/nan.steps"
printf '0.2 0 0\n0.2 0 inf\n' >"$tmp/inf.steps";      bad "an infinite step" --steps "$tmp/inf.steps"
printf '0.9 0 0\n' >"$tmp/far.steps";                 bad "a step beyond the limits" --steps "$tmp/far.steps"
printf 't_single_s -1\n0.2 0 0\n' >"$tmp/neg.steps";  bad "a negative duration in a file" --steps "$tmp/neg.steps"
printf '0.2 zero 0\n' >"$tmp/word.steps";             bad "a garbled step" --steps "$tmp/word.steps"
for i in $(seq 65); do echo "0.1 0 0"; done >"$tmp/many.steps"; bad "a full queue (65 steps)" --steps "$tmp/many.steps"
grep -q ':2:' <(printf '0.2 0 0\nnan 0 0\n' >"$tmp/n2.steps"; "$WP" --steps "$tmp/n2.steps" -o /dev/null 2>&1) &&
  pass "the message names the offending line" || fail "line number" "no ':2:' in the message"
exit 0
