#!/usr/bin/env bash
# tests/sil/test_sil_envelope.sh — the gait envelope on the simulated robot, in process: every
# corner of T_s {0.3, 0.6} s x T_dbl {0.05, 0.2} s x six step sequences at the gait's limits
# (6 x 0.3 m forward, 6 x 0.3 m back, 6 x the full lateral limit, 6 x 0.4 rad turns in place,
# 6 x 0.3 m with a 0.4 rad turn, a mixed sequence of all of them), 24 walks of about 1-2 s each.
# The acceptance of each corner: no fall, the measured COM within 3 cm RMS of the pattern's
# (com_rms_m) and, at the end, within 5 cm of the pattern's COM at rest (end_com_err_m).
# One PASS or FAIL line per corner. Without ENVELOPE_CORNERS (make test) it walks the 11
# corners the robot walks today (a guard against losing one: README "The gait envelope" lists
# the 13 it does not); ENVELOPE_CORNERS=all (make envelope) walks all 24 and fails on those 13;
# ENVELOPE_CORNERS="ts,tdbl,seq ..." walks only those.
set -u
cd "$(dirname "$0")/../.." || exit 1
W=${BUILDDIR:-build}/walksim
pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; }
[ -x "$W" ] || { fail "sil-envelope: $W is not built"; exit 0; }
dir=$(mktemp -d /tmp/stride-sil-envelope.XXXXXX)
trap 'rm -rf "$dir"' EXIT
. tests/sil/json_get.sh

# the gait's limits (gait_default_params): length 0.3 m, lateral (foot_sep - foot_width) / 2
# = 0.04 m, turn 0.4 rad
rep() { for _ in 1 2 3 4 5 6; do echo "$1"; done; }
seq_steps() {
  case $1 in
    fwd) rep "0.3 0 0" ;;
    back) rep "-0.3 0 0" ;;
    lateral) rep "0 0.04 0" ;;
    turn) rep "0 0 0.4" ;;
    fwdturn) rep "0.3 0 0.4" ;;
    # drawn once at random inside the limits (and kept, so the test is the same every run)
    mixed) printf '%s\n' "0.21 -0.03 0.12" "-0.3 0 0" "0.3 0.04 -0.4" "0.05 -0.04 0.31" \
             "-0.18 0.02 -0.22" "0.3 0 0.4" "0.27 -0.01 -0.37" "-0.3 0.04 0.1" "0 0 -0.4" \
             "0.12 0.03 0" ;;
  esac
}

corners=${ENVELOPE_CORNERS:-}
if [ -z "$corners" ]; then
  corners="0.3,0.05,lateral 0.3,0.05,turn 0.3,0.2,lateral 0.3,0.2,turn 0.6,0.05,back
    0.6,0.05,lateral 0.6,0.05,turn 0.6,0.05,mixed 0.6,0.2,lateral 0.6,0.2,turn 0.6,0.2,fwdturn"
elif [ "$corners" = all ]; then
  corners=
  for ts in 0.3 0.6; do for td in 0.05 0.2; do
    for q in fwd back lateral turn fwdturn mixed; do corners="$corners $ts,$td,$q"; done
  done; done
fi

npass=0; nall=0
for c in $corners; do
  IFS=, read -r ts td q <<<"$c"
  f="$dir/$ts-$td-$q"
  { echo "t_single_s $ts"; echo "t_double_s $td"; seq_steps "$q"; } >"$f.steps"
  "$W" --inproc --quiet --steps "$f.steps" --results "$f.json" >"$f.out" 2>"$f.err"
  rc=$?
  fell=$(json_get "$f.json" fell); rms=$(json_get "$f.json" com_rms_m); end=$(json_get "$f.json" end_com_err_m)
  tilt=$(json_get "$f.json" tilt_max_rad)
  what="sil-envelope: T_s $ts T_dbl $td $q"
  nall=$((nall + 1))
  if [ $rc -eq 0 ] && [ "$fell" = 0 ] && awk -v r="$rms" -v e="$end" 'BEGIN { exit !(r >= 0 && r <= 0.03 && e >= 0 && e <= 0.05) }'; then
    npass=$((npass + 1))
    pass "$what (COM rms $rms m, end $end m, max tilt $(awk -v t="$tilt" 'BEGIN { printf "%.1f", t * 57.29578 }') deg)"
  else
    fail "$what" "exit $rc, fell '$fell' (want 0), COM rms '$rms' m (<= 0.03), end '$end' m (<= 0.05), max tilt '$tilt' rad"
  fi
done
echo "sil-envelope: $npass of $nall corners inside the acceptance"
