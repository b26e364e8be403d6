#!/usr/bin/env bash
# tests/sil/test_sil_terrain.sh — the scenarios off flat ground, `stairs` (up five steps of
# 0.10 m with 0.25 m treads, turn round on the landing, down again) and `slope` (up a 10 deg
# ramp, turn round on its top, down again), on the terrain walksim gives them
# (sil/sim/sim_terrain.c), with the issue's acceptance:
#   no fall (tilt under 15 deg, pelvis above 80% of its height), no body-terrain collision (no
#   link but a sole touches the terrain, no foot box touches it with a side or an edge), no
#   latched fault (damping only at the scenario's end), COM within 3 cm RMS of the pattern,
#   every touchdown fully on its tread (one terrain face under the sole, the sole's rectangle
#   inside it, the contact patch inside the sole), the top reached and the start's level back.
#  1. the touchdown check itself, on the straight walk (flat controller, no terrain scenario):
#     a plate 5 mm high whose edge is under the 4th footprint: that touchdown is reported off
#     its tread, reaching about 8 cm past the edge, the others on theirs;
#  2. both scenarios in process (about 2 s each);
#  3. stairs over vcan (walksim and walkctl as two processes: sil/run stairs, one boot of the
#     environment; in the VM about 2 minutes on a free core for the whole walk): the same
#     acceptance, no lockstep miss, no bad frame, no watchdog trip, walkctl's own fault none.
#     The slope is left to part 2: its vcan run would cost as much again, and the transport is
#     the same. SIL_TERRAIN_VCAN=0 leaves this part out (1 and 2 take seconds).
# make test runs part 1 only: the robot does not walk the two scenarios yet (README "Stairs
# and slopes"), and a test that fails every run would hide every other failure. make terrain
# runs all three (TERRAIN_ACCEPT=1).
set -u
cd "$(dirname "$0")/../.." || exit 1
BUILDDIR=${BUILDDIR:-build}
export BUILDDIR

W=$BUILDDIR/walksim
pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; }
[ -x "$W" ] || { fail "sil-terrain: $W is not built"; exit 0; }
dir=$(mktemp -d /tmp/stride-sil-terrain.XXXXXX)
trap 'rm -rf "$dir"' EXIT
. tests/sil/json_get.sh

# check FILE LABEL KEY EXPR WHAT: awk decides (v is the value of KEY in FILE)
check() {
  local v
  v=$(json_get "$1" "$3")
  if [ -z "$v" ]; then fail "$2: $5: no $3 in $(basename "$1")"; return; fi
  if awk -v v="$v" "BEGIN { exit !($4) }"; then pass "$2: $5 ($3 = $v)"
  else fail "$2: $5: $3 = $v, wanted $4"; fi
}

# terrain_checks SIM.JSON LABEL TOP_Z FAULT: the acceptance on one run (FAULT: the controller's)
terrain_checks() {
  local f=$1 l=$2 top=$3 fault=$4
  [ -s "$f" ] || { fail "$l: walksim wrote no results: nothing to check"; return; }
  check "$f" "$l" all_exited 'v == 1' "every drive left motor mode at the end"
  check "$f" "$l" nan_count 'v == 0' "no NaN in the simulated state"
  check "$f" "$l" fell 'v == 0' "no fall"
  check "$f" "$l" tilt_max_rad 'v < 15 * 3.14159265 / 180' "torso tilt under 15 deg"
  check "$f" "$l" body_touch_ticks 'v == 0' "no link but the soles touches the terrain"
  check "$f" "$l" sole_edge_ticks 'v == 0' "no foot box touches the terrain with a side or an edge"
  check "$f" "$l" foot_collisions 'v == 0' "the feet never touch each other"
  check "$f" "$l" com_rms_m 'v >= 0 && v < 0.03' "measured COM within 3 cm RMS of the pattern's"
  check "$f" "$l" touchdowns 'v >= 20' "every step landed (touchdowns)"
  local n ok zmax oh
  n=$(json_get "$f" touchdowns); ok=$(json_get "$f" touchdowns_on_tread); oh=$(json_get "$f" overhang_max_m)
  if [ -n "$n" ] && [ "$n" = "$ok" ]; then
    pass "$l: every foot landed fully on its tread ($ok of $n, largest overhang $oh m)"
  else
    fail "$l: touchdowns on their tread: $ok of $n (largest overhang $oh m), wanted all"
  fi
  zmax=$(json_get "$f" 'touchdown.*.z_m' | sort -g | tail -n 1)
  if awk -v z="${zmax:-x}" -v t="$top" 'BEGIN { exit !(z + 0 > t - 0.01 && z + 0 < t + 0.01) }'; then
    pass "$l: reached the top (highest sole $zmax m, top $top m)"
  else
    fail "$l: highest sole ${zmax:-none} m, wanted the top at $top m"
  fi
  check "$f" "$l" final_z_m "v < $(json_get "$f" start_z_m) + 0.01 && v > $(json_get "$f" start_z_m) - 0.01" \
    "back down on the start's level"
  local we tr dt
  we=$(json_get "$f" walk_end_t_s); tr=$(json_get "$f" t_rest_s); dt=$(json_get "$f" damping_t_s)
  if awk -v we="$we" -v tr="$tr" -v dt="$dt" 'BEGIN { exit !(we >= 0 && dt >= we + tr - 0.01) }'; then
    pass "$l: damping only at the end (walk at rest $we s, rest $tr s, damping $dt s)"
  else
    fail "$l: damping at $dt s before the end of the walk ($we s) + rest ($tr s)"
  fi
  if [ "$fault" = none ]; then pass "$l: no latched fault"
  else fail "$l: the controller latched '$fault'"; fi
}

# 1. the touchdown check: a 5 mm plate from x = 0.58 m under the straight walk (the 4th
#    footprint, x 0.50 .. 0.71, reaches back over its edge); in process with the two scenarios
echo "box x=5.58 y=0 lx=10 ly=2 h=0.005" > "$dir/edge.wf"
"$W" --inproc --scenario straight --quiet --world "$dir/edge.wf" --results "$dir/edge.json" >"$dir/edge.out" 2>"$dir/edge.err" &
accept=${TERRAIN_ACCEPT:-0}
[ "$accept" = 1 ] && for s in stairs slope; do
  "$W" --inproc --scenario "$s" --quiet --results "$dir/$s.json" >"$dir/$s.out" 2>"$dir/$s.err" &
done
wait
n=$(json_get "$dir/edge.json" touchdowns); ok=$(json_get "$dir/edge.json" touchdowns_on_tread)
off=$(json_get "$dir/edge.json" 'touchdown.*.on_tread' | grep -n '^0$' | cut -d: -f1 | tr '\n' ' ')
oh=$(json_get "$dir/edge.json" touchdown.3.overhang_m)
x4=$(json_get "$dir/edge.json" touchdown.3.x_m)
if [ -n "$n" ] && [ "$off" = "4 " ] && awk -v o="${oh:-0}" 'BEGIN { exit !(o > 0.05 && o < 0.1) }' &&
   grep -q "^walksim: touchdown 4 .* not on its tread: one tread, overhang" "$dir/edge.err"; then
  pass "sil-terrain: a sole over a plate's edge is reported off its tread (touchdown 4 at x $x4 m, overhang $oh m; $ok of $n on tread)"
else
  fail "sil-terrain: plate edge: touchdowns off their tread '$off' (want '4 '), overhang '$oh' m (want 0.05..0.1), $ok of $n; log '$(head -c 300 "$dir/edge.err")'"
fi

[ "$accept" = 1 ] || { echo "sil-terrain: the stairs and slope acceptance is make terrain's (TERRAIN_ACCEPT=1)"; exit 0; }

# 2. in process
for s in stairs slope; do
  top=0.5; [ $s = slope ] && top=0.2204
  echo "  summary ($s, in process): $(sed 's/^walksim: //' "$dir/$s.out")"
  sed 's/^/  | /' "$dir/$s.err" | head -n 10
  terrain_checks "$dir/$s.json" "$s (in process)" $top "$(json_get "$dir/$s.json" ctrl_fault)"
done

# 3. stairs over vcan
[ "${SIL_TERRAIN_VCAN:-1}" = 0 ] && { echo "sil-terrain: SIL_TERRAIN_VCAN=0: no vcan run"; exit 0; }
mkdir -p "$dir/vcan"
sil/run stairs --results "$dir/vcan" --timeout "${SIL_TIMEOUT:-1200}" --no-progress 2>"$dir/vcan.err"
rc=$?
sed 's/^/  | /' "$dir/vcan.err" | tail -n 8
[ -s "$dir/vcan/summary.txt" ] && echo "  summary (stairs, vcan): $(sed 's/^walksim: //' "$dir/vcan/summary.txt")"
if [ "$rc" -eq 0 ] && [ -s "$dir/vcan/sim.json" ] && [ -s "$dir/vcan/ctl.json" ]; then
  pass "stairs (vcan): sil/run finished, walksim and walkctl exited 0, both results written"
else
  fail "stairs (vcan): sil/run exited $rc (see the runner's lines above)"
fi
if [ -s "$dir/vcan/sim.json" ]; then
  check "$dir/vcan/sim.json" "stairs (vcan)" lockstep_misses 'v == 0' "no lockstep miss"
  check "$dir/vcan/sim.json" "stairs (vcan)" frames_bad 'v == 0' "no malformed frame to a drive"
  check "$dir/vcan/sim.json" "stairs (vcan)" watchdog_trips 'v == 0' "no drive watchdog trip"
  terrain_checks "$dir/vcan/sim.json" "stairs (vcan)" 0.5 "$(json_get "$dir/vcan/ctl.json" fault)"
fi
