#!/usr/bin/env bash
# tests/sil/test_robustness_smoke.sh — the robustness benchmark (make robustness) on a handful
# of trials, so that the benchmark itself cannot rot: generator, GNU parallel, the one-trial
# runner, its classification, the report (table, JSON, PNGs).
#  1. the pipeline (tests/robustness/robustness.sh --smoke) runs its 4 trials and writes the
#     table, robustness.json with every trial, and three PNGs;
#  2. the undisturbed 6-step walk survives, and so does a 5 N s push on the standing robot
#     (0.09 m/s for 56 kg: well inside what the ankles hold);
#  3. a 150 N s sideways push in mid single support (2.7 m/s for 56 kg) is a fall, with its
#     reasons: a body other than the feet on the ground and the controller's tilt fault;
#  4. the runner does not guess: a world file walksim refuses is an error naming the line, and
#     results without the body-touch key are an error naming the key (a stand-in walksim);
#  5. compare.sh finds nothing changed between the run and itself, and names the trial and the
#     push limit when a copy has the walk fallen and the standing push limit lowered.
set -u
cd "$(dirname "$0")/../.." || exit 1
. tests/sil/json_get.sh
B=${BUILDDIR:-build}
W=$B/walksim
pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $1: $2"; }
[ -x "$W" ] || { fail "robustness-smoke" "$W is not built"; exit 0; }
command -v parallel >/dev/null || { fail "robustness-smoke" "GNU parallel is not installed (make deps)"; exit 0; }
dir=$(mktemp -d /tmp/stride-robust-smoke.XXXXXX)
trap 'rm -rf "$dir"' EXIT

# 1. the pipeline
tests/robustness/robustness.sh --smoke --walksim "$W" --out "$dir/out" >"$dir/table.txt" 2>"$dir/err"
rc=$?
n=$(awk -F'\t' 'NF >= 16' "$dir/out/results.tsv" 2>/dev/null | wc -l)
njson=$(json_get "$dir/out/robustness.json" 'results.*.id' | wc -l)
pngs=0
for p in push_polar survival scenarios; do
  head -c 8 "$dir/out/$p.png" 2>/dev/null | od -An -tx1 | grep -q '89 50 4e 47 0d 0a 1a 0a' && pngs=$((pngs + 1))
done
if [ $rc -eq 0 ] && [ "$n" -eq 4 ] && [ "${njson:-0}" -eq 4 ] && [ $pngs -eq 3 ] &&
   grep -q '^robustness: 4 trials, [0-9]* survived' "$dir/table.txt" && grep -q '^largest impulse survived' "$dir/table.txt"; then
  pass "robustness-smoke: 4 trials through GNU parallel, table, JSON (4 trials), 3 PNGs ($(grep -o '4 trials in [0-9]* s wall' "$dir/table.txt"))"
else
  fail "robustness-smoke: pipeline" "exit $rc, $n result lines, ${njson:-0} JSON trials, $pngs PNGs (want 0, 4, 4, 3); $(tail -n 2 "$dir/err" | tr '\n' ' ')"
fi

# the outcome and reasons of trial ID
outcome() { awk -F'\t' -v id="$1" '$1 == id { print $3 }' "$dir/out/results.tsv" 2>/dev/null; }
reasons() { awk -F'\t' -v id="$1" '$1 == id { print $4 }' "$dir/out/results.tsv" 2>/dev/null; }

# 2. known survivors
for id in gait-walk6 push-stand-d000-j005; do
  o=$(outcome "$id")
  if [ "$o" = survived ]; then
    pass "robustness-smoke: $id survived (tilt $(awk -F'\t' -v id="$id" '$1 == id { printf "%.1f deg", $9 * 57.2958 }' "$dir/out/results.tsv"))"
  else
    fail "robustness-smoke: $id" "outcome '${o:-none}' ($(reasons "$id")), want survived"
  fi
done

# 3. a push no 56 kg robot takes
id=push-walk-ss50-d090-j150
o=$(outcome "$id") r=$(reasons "$id")
case "$o,$r" in
  touch:*,*fault:tilt*) pass "robustness-smoke: $id is a fall: $r" ;;
  *) fail "robustness-smoke: $id" "outcome '${o:-none}', reasons '${r:-none}', want touch:BODY first and fault:tilt among them" ;;
esac

# 4. refusals and missing keys are errors, never survived
line=$(printf 'bad-world\tpush-walk\tpush t=1 impulse=500\tstand\t1\tmode=stand')
r=$(tests/robustness/run_trial.sh "$W" - "$line" | cut -f3)
case "$r" in
  error:refused:*world.txt:2:*) pass "robustness-smoke: a world file walksim refuses is an error naming its line ($r)" ;;
  *) fail "robustness-smoke: refused world file" "outcome '${r:-none}', want error:refused:...world.txt:2:..." ;;
esac
cat >"$dir/fakesim" <<'EOF'
#!/usr/bin/env bash
# a stand-in walksim: results with everything but the body-touch keys
while [ $# -gt 0 ]; do [ "$1" = --results ] && out=$2; shift; done
printf '{\n  "tilt_max_rad": 0.01,\n  "tilt_limit_rad": 0.35,\n  "ctrl_fault": "none",\n  "walk_end_t_s": 7.5,\n  "damping_t_s": 8.5,\n  "t_rest_s": 1.0,\n  "all_exited": 1,\n  "period_s": 0.001\n}\n' >"$out"
EOF
chmod +x "$dir/fakesim"
line=$(printf 'no-touch-key\tgait\t-\tstand\t1\tgait=stand')
r=$(tests/robustness/run_trial.sh "$dir/fakesim" - "$line" | cut -f3)
if [ "$r" = "error:results-lack:body_touch_ticks/first_touch_body" ]; then
  pass "robustness-smoke: results without the body-touch keys are an error naming them ($r)"
else
  fail "robustness-smoke: missing keys" "outcome '${r:-none}', want error:results-lack:body_touch_ticks/first_touch_body"
fi

# 5. comparing two runs
J=$dir/out/robustness.json
sed -e 's/"id": "gait-walk6", "group": "gait", "outcome": "survived"/"id": "gait-walk6", "group": "gait", "outcome": "tilt"/' \
    -e 's/"phase": "stand", "dir_deg": 0, "max_Ns": 5,/"phase": "stand", "dir_deg": 0, "max_Ns": 0,/' "$J" >"$dir/changed.json" 2>/dev/null
same=$(tests/robustness/compare.sh "$J" "$J" 2>&1 | tail -n +2)
diff=$(tests/robustness/compare.sh "$J" "$dir/changed.json" 2>&1 | tail -n +2)
if [ "$same" = "  no trial changed its outcome, no push limit moved, tracking within 20% / 1 mm and closure within 1 cm" ] &&
   [ "$(printf '%s\n' "$diff" | grep -c 'gait-walk6 *survived -> tilt\|push stand .*dir *0 deg: largest impulse survived 5 -> 0 N s')" -eq 2 ] &&
   [ "$(printf '%s\n' "$diff" | wc -l)" -eq 2 ]; then
  pass "robustness-smoke: compare.sh: nothing against itself; the fallen walk and the lowered push limit against a changed copy"
else
  fail "robustness-smoke: compare.sh" "against itself '$same'; against the changed copy '$(printf '%s' "$diff" | tr '\n' '|')'"
fi
