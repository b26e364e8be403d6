#!/usr/bin/env bash
# tests/sil/test_sil_circle.sh — walksim + walkctl over vcan (sil/run circle): the paper's walk,
# 20 steps turning pi/10 each, and back: final pelvis within 5 cm and 5 deg of the start, the
# full turn done, plus the common and walking checks (tests/sil/sil_scenario_lib.sh).
set -u
cd "$(dirname "$0")/../.." || exit 1
. tests/sil/sil_scenario_lib.sh
sil_run circle || exit 0
sil_common
sil_same_as_inproc
sil_walk
check closure_m 'v < 0.05' "back within 5 cm of the start"
check closure_yaw_rad 'v < 5 * 3.14159265 / 180' "heading within 5 deg of the start"
check yaw_turned_rad 'v > 1.9 * 3.14159265 || v < -1.9 * 3.14159265' "turned a full circle"
