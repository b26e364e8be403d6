#!/usr/bin/env bash
# tests/sil/test_sil_straight.sh — walksim + walkctl over vcan (sil/run straight): ten 0.15 m
# steps: no fall, no foot collision, COM within 3 cm RMS of the pattern, no lockstep miss, no
# damping before the end, no NaN (tests/sil/sil_scenario_lib.sh), and it got somewhere.
set -u
cd "$(dirname "$0")/../.." || exit 1
. tests/sil/sil_scenario_lib.sh
sil_run straight || exit 0
sil_common
sil_same_as_inproc
sil_walk
sx=$(simval start_x_m); fx=$(simval final_x_m)
if awk -v a="$sx" -v b="$fx" 'BEGIN { exit !(b - a > 1.0) }'; then pass "straight: walked forward $(awk -v a="$sx" -v b="$fx" 'BEGIN{printf "%.3f", b-a}') m"
else fail "straight: forward travel $sx -> $fx m, wanted over 1.0 m (ten 0.15 m steps)"; fi
