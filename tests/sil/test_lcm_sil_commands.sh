#!/usr/bin/env bash
# Commands drive a SIL walk end to end, on the simulated robot: `sil/run exec` runs
# tests/sil/lcm_sil_commands_inner.sh (walksim on an empty step file as the time master over
# vcan0..3, walkctl --clock sync --commands --key (the legs' ZMP compensation on, as always),
# commands signed and sent by lcmpub --commands --key over LCM, the command traffic recorded by
# lcm-logger). Then, here, from walksim's sim.json and trajectory,
# walkctl's ctl.json and summary, and the STRIDE_CMD_STATUS answers each lcmpub received (--answers, log2csv):
#  1. forward: 4 steps of 0.1 m move the pelvis forward (> 0.2 m in the 3.3 s after they were
#     sent: the compensation looks 0.8 s ahead, so a step is walked 0.8 s later, ctrl.h);
#  2. turn: 4 steps turning 0.2 rad turn the robot 0.8 rad, within 5 deg (the circle test's
#     heading tolerance over a full turn);
#  3. 10 000 hostile commands (NaN/inf, huge and out-of-envelope numbers, unknown kinds, bad
#     counts, replayed and stale sequence numbers, the last 2000 as a flood with no gap): every
#     one that arrived answered as refused with the reason written beside it in hostile.txt,
#     the validator's per-reason counters equal to those answers, the accepted count unchanged,
#     and the walk's end pose that of the valid commands alone (walksim --inproc --push with the
#     same commands at the same instants, no command channel);
#  4. stop: the walk comes to rest and ends normally; no fault, no missed SYNC, no lockstep
#     miss, no fall; walkctl accepted and applied exactly the 3 valid commands, every command
#     signed: none refused by the MAC check.
set -u
cd "$(dirname "$0")/../.."
B=${BUILDDIR:-build}
out=${LCM_SIL_CMD_RESULTS:-$B/test-results/lcm-sil-commands}
name="SIL commands"
pass() { echo "PASS: $name: $1"; }
fail() { echo "FAIL: $name: $1: $2"; }
for f in "$B/walkctl" "$B/walksim" "$B/lcmpub" "$B/log2csv"; do
  [ -x "$f" ] || { echo "FAIL: $name: $f is missing (make all first)"; exit 1; }
done
rm -rf "$out"
mkdir -p "$out"
# the commanded steps (the inner script's arguments)
FWD_M=0.1 TURN_LEN_M=0.05 TURN_RAD=0.2
turn_want=$(awk -v t="$TURN_RAD" 'BEGIN { print 4 * t }')
t0=$SECONDS
BUILDDIR=$B sil/run exec --results "$out" --timeout "${SIL_TIMEOUT:-600}" -- \
  bash tests/sil/lcm_sil_commands_inner.sh "$out" "$FWD_M" "$TURN_LEN_M" "$TURN_RAD" >"$out/sil-run.out" 2>&1
rc=$?
wall=$((SECONDS - t0))
env=$(sed -n 's/^sil\/run: environment: //p' "$out/sil-run.out" | head -1)
tv() { awk -v k="$1" '$1 == k { print $2 }' "$out/times.txt" 2>/dev/null | head -1; }
if [ $rc -eq 0 ] && [ "$(tv walkctl_exit)" = 0 ] && [ "$(tv walksim_exit)" = 0 ] && [ -s "$out/sim.json" ] &&
   [ -s "$out/ctl.json" ] && [ -s "$out/cmd.lcmlog" ]; then
  pass "sil/run exec finished in $wall s (${env:-?}); walksim and walkctl exited 0"
else
  fail "sil/run exec" "exit $rc after $wall s, walkctl $(tv walkctl_exit), walksim $(tv walksim_exit); $(tail -3 "$out/inner.log" "$out/sil-run.out" 2>/dev/null | tr '\n' ' ')"
fi
[ -s "$out/sim.json" ] || { fail "results" "no sim.json: nothing more to check"; exit 1; }

. tests/sil/json_get.sh
simval() { json_get "$out/sim.json" "$1"; }
# the pelvis at simulated time T (the trajectory row at or just before T): "x y yaw"
at() { awk -F, -v t="$1" 'NR > 1 && NF == 29 && $1 <= t + 1e-9 { r = $2 " " $3 " " $5 } END { print r }' "$out/traj.csv"; }
t_fwd=$(awk '$1 == "forward" { print $3 }' "$out/times.txt")
t_turn=$(awk '$1 == "turn" { print $3 }' "$out/times.txt")
t_h0=$(tv hostile_begin); t_h1=$(tv hostile_end)
t_stop=$(awk '$1 == "stop" { print $3 }' "$out/times.txt")

# 1. forward: the 4 steps are walked in the 3.3 s after they were sent (0.8 s of look-ahead,
#    the walk's start, then 4 x 0.5 s); yaw 0 at the start: forward is +x; more than 2 of the 4
#    steps asked
p0=$(at "${t_fwd:-0}"); p1=$(at "$(awk -v t="${t_fwd:-0}" 'BEGIN { print t + 3.3 }')")
fw=$(awk -v a="$p0" -v b="$p1" 'BEGIN { split(a, p, " "); split(b, q, " "); if (a == "" || b == "") exit 1
  printf "%.3f", q[1] - p[1] }') || fw=
if [ -n "$fw" ] && awk -v d="$fw" -v l="$FWD_M" 'BEGIN { exit !(d > 2 * l) }'; then
  pass "forward command: the pelvis moved $fw m forward in 3.3 s (4 steps of $FWD_M m commanded)"
else
  fail "forward command" "pelvis moved '${fw:-?}' m forward from t ${t_fwd:-?} s"
fi

# 2. turn: the whole run's unwrapped yaw (only the turn command turns)
yt=$(simval yaw_turned_rad)
if [ -n "$yt" ] && awk -v v="$yt" -v w="$turn_want" 'BEGIN { d = v - w; exit !(d < 0.0873 && d > -0.0873) }'; then
  pass "turn command: the robot turned $yt rad (4 x $TURN_RAD = $turn_want commanded, within 5 deg)"
else
  fail "turn command" "yaw turned '${yt:-?}' rad, want $turn_want +- 0.0873"
fi

# 3. the hostile 10 000: the answers as the senders received them, in the order sent
"$B/log2csv" "$out/cmd.lcmlog" --out "$out/csv" 2>"$out/log2csv.err" ||
  fail "log2csv of cmd.lcmlog" "$(head -1 "$out/log2csv.err")"
st=$out/answers.csv
: >"$st"
for k in forward turn hostile0 hostile1 hostile2 hostile3 flood stop; do
  if "$B/log2csv" "$out/ans-$k.lcmlog" --out "$out/ans-$k" 2>>"$out/log2csv.err" &&
     [ -s "$out/ans-$k/STRIDE_CMD_STATUS.csv" ]; then
    if [ -s "$st" ]; then tail -n +2 "$out/ans-$k/STRIDE_CMD_STATUS.csv" >>"$st"
    else cat "$out/ans-$k/STRIDE_CMD_STATUS.csv" >"$st"; fi
  else
    fail "answers to $k" "no STRIDE_CMD_STATUS in $out/ans-$k.lcmlog ($(tail -1 "$out/log2csv.err"))"
  fi
done
col() { awk -F, -v name="$2" 'NR == 1 { for (k = 1; k <= NF; k++) if ($k == name) c = k; next } { print $c }' "$1"; }
# seq,reason_code,accepted,n_accepted,n_rejected in arrival order
rows=$(paste -d, <(col "$st" seq) <(col "$st" reason_code) <(col "$st" accepted) \
                 <(col "$st" n_accepted) <(col "$st" n_rejected) 2>/dev/null)
valid=$(echo "$rows" | awk -F, '$1 == 1 || $1 == 2 || $1 == 10 { if ($3 == 1) print $1 }' | tr '\n' ' ')
# the hostile answers: everything between the turn's answer and the stop's
hrows=$(echo "$rows" | awk -F, 'f && $1 == 10 && $3 == 1 { exit } f { print } $1 == 2 && $3 == 1 { f = 1 }')
n_h=$(echo "$hrows" | grep -c .)
n_h_ok=$(echo "$hrows" | awk -F, '$3 != 0' | wc -l)
# each answer against the reason written in hostile.txt: by seq for the unique ones (>= 100000),
# by count per reason for the reused ones
mism=$(awk -F, 'NR == FNR { split($0, a, "#"); split(a[1], f, " "); want[f[1]] = a[2] + 0
  if (f[1] < 100000) nwant[a[2] + 0]++; next }
  $1 >= 100000 { if (!($1 in want) || want[$1] != $2) { bad++; if (bad <= 3) m = m " seq " $1 " code " $2 } ; next }
  { ngot[$2]++ }
  END { for (r in nwant) if (ngot[r] != nwant[r]) m = m " reason " r ": " ngot[r] + 0 " of " nwant[r]
        print bad + 0 m }' "$out/hostile.txt" <(echo "$hrows"))
acc0=$(echo "$hrows" | head -1 | cut -d, -f4)
n_moved=$(echo "$hrows" | awk -F, -v a="$acc0" '$4 != a' | wc -l)
if [ "$n_h" -eq 10000 ] && [ "$n_h_ok" -eq 0 ] && [ "$mism" = 0 ] && [ "$acc0" = 2 ] && [ "$n_moved" -eq 0 ]; then
  pass "10000 hostile commands: all 10000 answered refused, each with its expected reason; accepted count held at 2"
else
  fail "10000 hostile commands" "$n_h answered (of 10000), $n_h_ok accepted, mismatches '$mism', accepted count $acc0 (moved $n_moved times)"
fi
# the validator's counters (the stop's answer) against what was sent
for c in 2 3 4 5 7 8; do
  eval "w$c=\$(grep -c '# $c\$' \"$out/hostile.txt\")"
  eval "g$c=\$(col \"$st\" n_by_reason_$c | tail -1)"
done
stop_row=$(echo "$rows" | awk -F, '$1 == 10 && $3 == 1' | tail -1)
if [ "$g2" = "$w2" ] && [ "$g3" = "$w3" ] && [ "$g4" = "$w4" ] && [ "$g5" = "$w5" ] && [ "$g7" = "$w7" ] &&
   [ "$g8" = "$w8" ] && [ "$(echo "$stop_row" | cut -d, -f5)" = 10000 ]; then
  pass "validator counters: kind $g2, count $g3, non-finite $g4, range $g5, replay $g7, stale $g8 = what was sent; 10000 rejected"
else
  fail "validator counters" "got kind $g2 count $g3 nonfinite $g4 range $g5 replay $g7 stale $g8, sent $w2 $w3 $w4 $w5 $w7 $w8; stop answer '$stop_row'"
fi
# the walk did not change: the final pose is that of the valid commands alone, i.e. of walksim
# --inproc handed the same commands at the instants they were sent (--push), no command
# channel; an accepted hostile step (0.1..0.25 m, +-0.35 rad, 2 to 4 of them) would move it by
# more than the 5 cm / 5 deg allowed
{ for i in 1 2 3 4; do echo "${t_fwd:-0} step $FWD_M 0 0"; done
  for i in 1 2 3 4; do echo "${t_turn:-0} step $TURN_LEN_M 0 $TURN_RAD"; done; echo "${t_stop:-0} stop"; } >"$out/ref-push.txt"
echo "# no steps of its own: the walk is the commands'" >"$out/ref-none.txt"
"$B/walksim" --inproc --steps "$out/ref-none.txt" --push "$out/ref-push.txt" --results "$out/ref.json" --quiet \
  >/dev/null 2>"$out/ref.err"
refv() { json_get "$out/ref.json" "$1"; }
pose=$(awk -v x="$(simval final_x_m)" -v y="$(simval final_y_m)" -v x0="$(simval start_x_m)" -v y0="$(simval start_y_m)" \
  -v w="$(simval yaw_turned_rad)" -v rx="$(refv final_x_m)" -v ry="$(refv final_y_m)" -v rx0="$(refv start_x_m)" \
  -v ry0="$(refv start_y_m)" -v rw="$(refv yaw_turned_rad)" 'BEGIN { if (rx == "") exit 1
  d = sqrt(((x - x0) - (rx - rx0))^2 + ((y - y0) - (ry - ry0))^2); e = w - rw; if (e < 0) e = -e
  printf "%.3f %.3f %.3f %.3f %.3f %.3f", d, e, x - x0, y - y0, rx - rx0, ry - ry0 }') || pose=
if [ -n "$pose" ] && awk -v s="$pose" 'BEGIN { split(s, a, " "); exit !(a[1] < 0.05 && a[2] < 0.0873) }'; then
  set -- $pose
  pass "the walk unchanged by the hostile commands: ends at ($3, $4) m, the valid steps alone at ($5, $6) m: $1 m apart, yaw $2 rad apart"
else
  fail "the walk unchanged by the hostile commands" "pose vs the valid steps alone (distance, yaw, x, y, ref x, ref y): '${pose:-no reference run}'"
fi

# 4. the stop and the run's health
sum=$(grep -E '^walkctl: commands:' "$out/walkctl.log")
if [ "$valid" = "1 2 10 " ] && echo "$sum" | grep -qE ': 10003 received, 3 accepted, 10000 rejected, 3 applied, 0 refused'; then
  pass "accepted = the 3 valid commands (forward, turn, stop), all applied: '$sum'"
else
  fail "accepted = the valid commands" "accepted seqs '$valid', summary '$sum'"
fi
mac=$(grep -E '^walkctl: commands refused by the MAC check:' "$out/walkctl.log")
if grep -q 'listening for commands on STRIDE_CMD (signed with the --key only)' "$out/walkctl.log" &&
   echo "$mac" | grep -q ': 0 unsigned, 0 another key, 0 bad MAC, 0 dated outside this run'; then
  pass "the walk was driven by signed commands: walkctl took signed ones only and refused none by the MAC"
else
  fail "signed commands" "'$(grep -m1 'listening for commands' "$out/walkctl.log")', '$mac'"
fi
# walkctl's own mode log (walksim's walk_end_t_s is that of its own, empty, step file)
mt() { paste <(json_get "$out/ctl.json" 'modes.*.mode') <(json_get "$out/ctl.json" 'modes.*.t_s') | awk -v m="$1" '$1 == m { print $2; exit }'; }
we=$(mt stop); dt=$(mt damping)
rest=$(awk -F, -v a="${we:-1e9}" -v b="${dt:-0}" 'NR > 1 && NF == 29 && $1 >= a && $1 <= b - 0.05 {
    if (!n++) { x0 = $2; y0 = $3 } d = sqrt(($2 - x0)^2 + ($3 - y0)^2); if (d > dm) dm = d }
  END { if (n) printf "%.4f", dm }' "$out/traj.csv")
if grep -q 'ended in done' "$out/walkctl.log" && [ -n "$we" ] && [ -n "$dt" ] &&
   awk -v we="$we" -v ts="${t_stop:-1e9}" -v r="${rest:-1}" 'BEGIN { exit !(we > ts && r < 0.01) }'; then
  pass "stop: walkctl at rest (mode stop) at t $we s (stop sent at $t_stop), pelvis still within $rest m until damping at $dt s; ended in done"
else
  fail "stop" "mode stop at ${we:-?} s (stop sent at ${t_stop:-?}), damping ${dt:-?}, pelvis moved ${rest:-?} m at rest; $(grep 'ended in' "$out/walkctl.log")"
fi
ms=$(json_get "$out/ctl.json" counters.missed_sync)
lm=$(simval lockstep_misses); fell=$(simval fell); nan=$(simval nan_count); wd=$(simval watchdog_trips)
if [ "$(json_get "$out/ctl.json" fault)" = none ] && [ "${ms:-x}" = 0 ] && [ "$lm" = 0 ] && [ "$fell" = 0 ] &&
   [ "$nan" = 0 ] && [ "$wd" = 0 ]; then
  pass "no fault, missed_sync 0, lockstep_misses 0, no fall, no NaN, no watchdog trip ($(simval ticks) ticks)"
else
  fail "run health" "fault '$(json_get "$out/ctl.json" fault)', missed_sync ${ms:-?}, lockstep_misses ${lm:-?}, fell ${fell:-?}, nan ${nan:-?}, watchdog ${wd:-?}"
fi
