#!/usr/bin/env bash
# tests/sil/test_sil_stand.sh — walksim + walkctl over vcan (sil/run stand): the robot stands
# in its walking posture after the stand ramp, the pelvis within 1 cm of its target, no damping
# before the end, and the common checks (tests/sil/sil_scenario_lib.sh).
set -u
cd "$(dirname "$0")/../.." || exit 1
. tests/sil/sil_scenario_lib.sh
sil_run stand || exit 0
sil_common
sil_same_as_inproc
te=$(simval damping_t_s); tw=$(simval t_walk_s)
if awk -v a="$te" -v b="$tw" 'BEGIN { exit !(a - b >= 5.0) }'; then pass "stand: stood $(awk -v a="$te" -v b="$tw" 'BEGIN{print a-b}') s after the stand ramp"
else fail "stand: stood only $te - $tw s after the stand ramp, wanted 5 s (the stand scenario's t_rest_s)"; fi
check stand_samples 'v > 400' "the stand hold was measured"
check stand_err_max_m 'v >= 0 && v < 0.01' "pelvis within 1 cm of its target during the hold"
check stand_fz_mean_N 'v > 0.98 * 56 * 9.80665 && v < 1.02 * 56 * 9.80665' "the ground carries 56 kg x g"
