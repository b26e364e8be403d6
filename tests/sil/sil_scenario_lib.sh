# tests/sil/sil_scenario_lib.sh — shared by tests/sil/test_sil_<scenario>.sh (sourced, not a test).
#
# sil_run SCENARIO: one `sil/run SCENARIO` (walksim + walkctl over vcan0..3: native vcan in a
# network namespace, or inside the VM) into a fresh results directory $dir; then the checks
# read walksim's sim.json (sim.h's keys) and walkctl's ctl.json through tests/sil/json_get.sh.
# Every check prints PASS: or FAIL: with the measured value.

pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; }

# The value of a top-level key of sim.json, as the file writes it (tests/sil/json_get.sh).
. tests/sil/json_get.sh
simval() { json_get "$dir/sim.json" "$1"; }

# check NAME EXPR-ON-v: awk decides (v is the value of key NAME), e.g. check closure_m 'v < 0.05'
check() {
  local key=$1 expr=$2 what=$3 v
  v=$(simval "$key")
  if [ -z "$v" ]; then fail "$scen: $what: no $key in sim.json"; return; fi
  if awk -v v="$v" "BEGIN { exit !($expr) }"; then pass "$scen: $what ($key = $v)"
  else fail "$scen: $what: $key = $v, wanted $expr"; fi
}

sil_run() {
  scen=$1
  dir=$(mktemp -d /tmp/stride-sil-$scen.XXXXXX)
  trap 'rm -rf "$dir"' EXIT
  BUILDDIR=${BUILDDIR:-build} sil/run "$scen" --results "$dir" --timeout "${SIL_TIMEOUT:-1200}" --no-progress 2> "$dir/.runner.err"
  rc=$?
  sed 's/^/  | /' "$dir/.runner.err" | tail -n 20
  [ -s "$dir/summary.txt" ] && echo "  summary: $(cat "$dir/summary.txt")"
  if [ "$rc" -eq 0 ] && [ -s "$dir/sim.json" ] && [ -s "$dir/ctl.json" ]; then
    pass "$scen: sil/run finished, walksim and walkctl exited 0, both results written"
  else
    fail "$scen: sil/run exited $rc (see the runner's lines above)"
  fi
  [ -s "$dir/sim.json" ] || { fail "$scen: no sim.json: nothing more to check"; return 1; }
  return 0
}

# What every scenario must show.
sil_common() {
  check all_exited 'v == 1' "every drive left motor mode at the end"
  check lockstep_misses 'v == 0' "no lockstep miss"
  check nan_count 'v == 0' "no NaN in the simulated state"
  check fell 'v == 0' "no fall"
  local zn; zn=$(simval pelvis_z_nominal_m)
  check pelvis_z_min_m "v > 0.8 * $zn" "pelvis above 80% of its nominal height"
  check tilt_max_rad 'v < 15 * 3.14159265 / 180' "torso tilt under 15 deg"
  check foot_collisions 'v == 0' "the feet never touch"
  check foot_sep_min_m 'v > 0' "smallest foot clearance positive"
  check frames_bad 'v == 0' "no malformed frame to a drive"
  check watchdog_trips 'v == 0' "no drive watchdog trip"
  # no damping but the scenario's own end: damping begins after the walk's rest hold
  local we tr dt
  we=$(simval walk_end_t_s); tr=$(simval t_rest_s); dt=$(simval damping_t_s)
  if awk -v we="$we" -v tr="$tr" -v dt="$dt" 'BEGIN { exit !(we >= 0 && dt >= we + tr - 0.01) }'; then
    pass "$scen: damping only at the end (walk at rest $we s, rest $tr s, damping $dt s)"
  else
    fail "$scen: damping at $dt s before the end of the walk ($we s) + rest ($tr s)"
  fi
  local ms
  ms=$(json_get "$dir/ctl.json" counters.missed_sync)
  if [ "${ms:-x}" = 0 ]; then pass "$scen: walkctl saw every SYNC (no counter jump)"
  else fail "$scen: walkctl missed_sync = ${ms:-missing}"; fi
  if [ "$(json_get "$dir/ctl.json" fault)" = none ]; then pass "$scen: walkctl reports no fault"
  else fail "$scen: walkctl fault: '$(json_get "$dir/ctl.json" fault)', damping reason '$(json_get "$dir/ctl.json" damping_reason)'"; fi
}

sil_walk() {
  check com_rms_m 'v >= 0 && v < 0.03' "measured COM within 3 cm RMS of the pattern's"
  check com_samples 'v > 1000' "COM tracked over the walk"
}

# The same scenario in process (walksim --inproc: the same controller tick, the in-memory bus)
# must give the same run: lockstep makes the SIL deterministic. On the same CPU, that is: the
# host's libm picks its code by the CPU's features (FMA, AVX2), and the VM's emulated CPU has
# others, so a last-bit difference in a sine grows over 16 s of contacts to a tenth of a
# millimetre. When the vcan run was in the VM, the in-process one runs there too.
sil_same_as_inproc() {
  local w=${BUILDDIR:-build}/walksim k a b ok=1 where=here
  if grep -q '^vm' "$dir/environment.txt" 2>/dev/null; then
    where="in the VM"
    BUILDDIR=${BUILDDIR:-build} sil/run exec --env vm --results "$dir" --timeout "${SIL_TIMEOUT:-1200}" -- \
      "$w" --inproc --scenario "$scen" --results "$dir/inproc.json" --quiet > /dev/null 2> "$dir/.inproc.err"
  else
    "$w" --inproc --scenario "$scen" --results "$dir/inproc.json" --quiet > /dev/null 2> "$dir/.inproc.err"
  fi
  if [ $? -ne 0 ] || [ ! -s "$dir/inproc.json" ]; then
    fail "$scen: walksim --inproc ($where) did not finish: $(tail -n 1 "$dir/.inproc.err")"; return
  fi
  for k in ticks final_x_m final_y_m final_z_m final_yaw_rad com_rms_m foot_sep_min_m; do
    a=$(simval "$k")
    b=$(json_get "$dir/inproc.json" "$k")
    [ -n "$a" ] && [ "$a" = "$b" ] || { ok=0; echo "  $k: vcan $a, inproc $b"; }
  done
  [ $ok = 1 ] && pass "$scen: over vcan and in process ($where) the run is the same, tick for tick" \
              || fail "$scen: the vcan run differs from the in-process one (above)"
}
