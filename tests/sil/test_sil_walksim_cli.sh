#!/usr/bin/env bash
# tests/sil/test_sil_walksim_cli.sh — walksim's command line and results file, in process (no
# CAN needed): --help, refused options (exit 2 with a reason), a step file, the results keys
# the SIL tests read, the trajectory CSV, the snapshot file, and the progress on stderr.
set -u
cd "$(dirname "$0")/../.." || exit 1
. tests/sil/json_get.sh
W=${BUILDDIR:-build}/walksim
pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; }
[ -x "$W" ] || { fail "walksim-cli: $W is not built"; exit 0; }
dir=$(mktemp -d /tmp/stride-walksim-cli.XXXXXX)
trap 'rm -rf "$dir"' EXIT

out=$("$W" --help 2>&1); rc=$?
[ $rc -eq 0 ] && grep -q -- '--inproc' <<<"$out" && grep -q -- '--scenario' <<<"$out" && grep -q circle <<<"$out" \
  && pass "walksim-cli: --help exits 0 and names the options and scenarios" \
  || fail "walksim-cli: --help (exit $rc)"

refuse() { # refuse WHAT ARGS...: exit 2 and a line on stderr naming the problem
  local what=$1; shift
  "$W" "$@" > "$dir/o" 2> "$dir/e"; local rc=$?
  if [ $rc -eq 2 ] && [ -s "$dir/e" ] && [ ! -s "$dir/o" ]; then pass "walksim-cli: refuses $what ($(head -n 1 "$dir/e"))"
  else fail "walksim-cli: $what: exit $rc, stderr '$(head -n 1 "$dir/e")'"; fi
}
refuse "no bus choice" --scenario stand
refuse "both --can and --inproc" --can vcan0 --inproc --scenario stand
refuse "no scenario" --inproc
refuse "an unknown scenario" --inproc --scenario moonwalk
refuse "an unknown option" --inproc --scenario stand --warp 9
refuse "a rate that is not a number" --inproc --scenario stand --rate fast
refuse "a rate out of range" --inproc --scenario stand --rate 1e9
refuse "a negative substep count" --inproc --scenario stand --substeps -1
refuse "a missing value" --inproc --scenario
refuse "decreasing snapshot times" --inproc --scenario stand --snap "$dir/s" --snap-times 2,1
printf '0.1 0 0\n0.1 0 zz\n' > "$dir/bad.steps"
refuse "a bad step file line" --inproc --steps "$dir/bad.steps"
refuse "a missing step file" --inproc --steps "$dir/none.steps"
refuse "an unknown progress mode" --inproc --scenario stand --progress loud
refuse "a progress interval out of range" --inproc --scenario stand --progress-every 0

printf '# two short steps\n0.05 0 0\n0.05 0 0\n' > "$dir/two.steps"
"$W" --inproc --steps "$dir/two.steps" --results "$dir/r.json" --traj "$dir/t.csv" --traj-every 50 \
     --snap "$dir/s.snap" --snap-times 0.5,3.2 > "$dir/o" 2> "$dir/e"; rc=$?
if [ $rc -eq 0 ] || [ $rc -eq 1 ]; then pass "walksim-cli: a step file runs (exit $rc)"; else fail "walksim-cli: step file run exit $rc"; fi
grep -q '^walksim: scenario .* lockstep misses 0  NaN 0$' "$dir/o" \
  && pass "walksim-cli: one summary line on stdout" || fail "walksim-cli: summary: $(cat "$dir/o")"
missing=""
for k in scenario mode ticks duration_s all_exited final_x_m final_yaw_rad closure_m closure_yaw_rad \
         com_rms_m stand_err_max_m pelvis_z_min_m tilt_max_rad fell foot_sep_min_m foot_collisions \
         lockstep_misses nan_count damping_t_s walk_end_t_s t_rest_s mass_kg realtime_factor ode_share; do
  json_get "$dir/r.json" "$k" >/dev/null || missing="$missing $k"
done
[ -z "$missing" ] && pass "walksim-cli: the results file has every key the tests read" \
                  || fail "walksim-cli: results keys missing:$missing"
[ "$(json_get "$dir/r.json" mass_kg)" = 56.000000 ] && pass "walksim-cli: the simulated robot weighs 56 kg" \
  || fail "walksim-cli: mass: '$(json_get "$dir/r.json" mass_kg)', want 56.000000"
rows=$(($(wc -l < "$dir/t.csv") - 1)); ticks=$(json_get "$dir/r.json" ticks)
[ -n "$ticks" ] && [ "$rows" -eq $((ticks / 50)) ] && head -n 1 "$dir/t.csv" | grep -q '^t_s,pelvis_x' \
  && pass "walksim-cli: trajectory CSV: header and one row per 50 ticks ($rows rows, $ticks ticks)" \
  || fail "walksim-cli: trajectory CSV has $rows rows for $ticks ticks"
n=$(grep -c '^# index' "$dir/s.snap"); e=$(grep -cE '^-?[0-9]' "$dir/s.snap")
# 2 instants x (12 link boxes + 2 foot boxes; each leg's foot link drawn as its collision box) x 12 edges
[ "$n" -eq 2 ] && [ "$e" -eq $((2 * 13 * 12)) ] && pass "walksim-cli: 2 snapshots of 13 boxes, 12 edges each" \
  || fail "walksim-cli: snapshots: $n instants, $e edges"

# progress on stderr: stand is 8.7 s of controller time (3 s to the walking posture, 5.2 s of
# rest, 0.5 s of damping, a tick to leave motor mode)
"$W" --inproc --scenario stand --progress lines --progress-every 0.05 >/dev/null 2>"$dir/pl"
np=$(grep -cE '^walksim: progress [0-9]+\.[0-9] / 8\.7 s simulated \([0-9]+%\), [0-9]+ s wall$' "$dir/pl")
last=$(grep '^walksim: progress' "$dir/pl" | tail -n 1)
if [ "$np" -ge 2 ] && [[ "$last" == "walksim: progress 8.7 / 8.7 s simulated (100%),"* ]]; then
  pass "walksim-cli: --progress lines: $np lines of simulated seconds out of the scenario's, the last '$last'"
else fail "walksim-cli: --progress lines: $np report lines, last '$last' (want >= 2, the last at 8.7 / 8.7 s)"; fi
"$W" --inproc --scenario stand --progress tty --progress-every 0.05 >/dev/null 2>"$dir/pt"
cr=$(printf '\r') esc=$(printf '\033')
nt=$(grep -o "${cr}walksim: progress [0-9.]* / 8\.7 s simulated ([0-9]*%), [0-9]* s wall${esc}\[K" "$dir/pt" | wc -l)
if [ "$nt" -ge 2 ] && [ "$(head -n 1 "$dir/pt" | grep -o "${cr}" | wc -l)" -eq "$nt" ] &&
   head -n 1 "$dir/pt" | grep -q "8\.7 / 8\.7 s simulated (100%), [0-9]* s wall${esc}\[K$"; then
  pass "walksim-cli: --progress tty: $nt reports rewriting one line, ended at 100% before the next message"
else fail "walksim-cli: --progress tty: $nt in-place reports; first line ends '$(head -n 1 "$dir/pt" | tr '\r\033' '|^' | tail -c 160)'"; fi
"$W" --inproc --scenario stand --progress lines --no-progress >/dev/null 2>"$dir/pn"
"$W" --inproc --scenario stand --progress tty --quiet >/dev/null 2>"$dir/pq"
"$W" --inproc --scenario stand --max-s 0.5 >/dev/null 2>"$dir/pd" # a log, well under the 5 s interval
if ! grep -q 'progress' "$dir/pn" "$dir/pq" "$dir/pd"; then
  pass "walksim-cli: no progress with --no-progress, with --quiet, nor by default in a log for a run under 5 s"
else fail "walksim-cli: progress where none was wanted: $(grep -l progress "$dir/pn" "$dir/pq" "$dir/pd" | tr '\n' ' ')"; fi
