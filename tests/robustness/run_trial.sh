#!/usr/bin/env bash
# tests/robustness/run_trial.sh — run one robustness trial and say whether the robot survived.
#
#   run_trial.sh WALKSIM KEEPDIR LINE
#
# LINE is one line of gen_trials.sh (id, group, world, scenario, seed, params; tab-separated).
# ROBUST_WALKSIM_ARGS (may be unset): more walksim options for the trial, split at spaces.
# The trial runs in process (walksim --inproc, at most 60 simulated and 300 wall seconds) in a
# directory of its own; its results JSON is kept as KEEPDIR/ID.json (KEEPDIR '-': not kept).
# Prints one tab-separated line:
#   id group outcome reasons closure_m closure_yaw_rad com_rms_m com_err_max_m tilt_max_rad
#   body_touch_ticks ctrl_fault walk_end_t_s damping_t_s wall_s cpu_s params
# (cpu_s: walksim's user + system time, what the trial costs on a free core)
# outcome is 'survived' or the first reason; reasons lists every one that applies, in order:
#   error:WHAT       walksim refused the trial (bad world or step file, exit 2: its message),
#                    or wrote no results, or results that are not JSON, or they lack a key
#                    the criteria need
#   touch:BODY       a body other than the feet touched the ground (the first one that did)
#   tilt             the torso tilted past the robot table's limit (tilt_limit_rad)
#   fault:NAME       the controller latched damping (ctrl.h's fault name)
#   no-rest          the walk did not end at rest: the pattern never came to rest, or damping
#                    came before the rest after it was held (t_rest_s)
#   no-end           the run did not end with every drive out of motor mode (time limit)
#   edge             (group climb) a foot box touched the terrain with a side or an edge
#   tread:K/N        (group climb) only K of the N touchdowns were fully on their tread
# Exit status 0 whenever the line was understood (the outcome is in the output), 2 otherwise.
set -u
[ $# -eq 3 ] || { echo "usage: run_trial.sh WALKSIM KEEPDIR LINE" >&2; exit 2; }
walksim=$1 keep=$2
IFS=$'\t' read -r id group world scenario seed params <<<"$3"
if [ -z "${params:-}" ] || [ -z "$id" ]; then
  echo "run_trial.sh: a trial line has 6 tab-separated fields: '$3'" >&2
  exit 2
fi
case "$id" in *[!A-Za-z0-9._+-]*) echo "run_trial.sh: bad trial id '$id'" >&2; exit 2 ;; esac
tmp=$(mktemp -d "${TMPDIR:-/tmp}/stride-robust.XXXXXX")
trap 'rm -rf "$tmp"' EXIT

args=(--inproc --quiet --max-s 60 --results "$tmp/r.json")
read -r -a extra <<<"${ROBUST_WALKSIM_ARGS:-}"
args+=(${extra[@]+"${extra[@]}"})
if [ "$world" != - ]; then
  { echo "seed $seed"; tr ';' '\n' <<<"$world"; } >"$tmp/world.txt"
  args+=(--world "$tmp/world.txt")
fi
case "$scenario" in
  steps:*) tr ';' '\n' <<<"${scenario#steps:}" >"$tmp/steps.txt"; args+=(--steps "$tmp/steps.txt") ;;
  *) args+=(--scenario "$scenario") ;;
esac
t0=$(date +%s.%N)
TIMEFORMAT='%U %S'
{ time timeout 300 "$walksim" "${args[@]}" >"$tmp/out" 2>"$tmp/err"; } 2>"$tmp/time"
rc=$?
wall=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.2f", b - a }')
cpu=$(awk '{ c = $1 + $2 } END { printf "%.2f", c }' "$tmp/time")
[ "$keep" != - ] && [ -s "$tmp/r.json" ] && cp "$tmp/r.json" "$keep/$id.json"

# walksim's results: its top-level values as the file writes them, "key<TAB>value" a line (python3's
# json); a file that is not JSON: one line "-<TAB>not-json"; none: nothing
flat() {
  [ -s "$1" ] || return 0
  python3 -c '
import json, sys
try:
    with open(sys.argv[1]) as f:
        doc = json.load(f, parse_float=str, parse_int=str)
except (OSError, ValueError):
    doc = None
if not isinstance(doc, dict):
    print("-\tnot-json")
    sys.exit(0)
for k, v in doc.items():
    if not isinstance(v, (dict, list)):
        print("%s\t%s" % (k, v if isinstance(v, str) else json.dumps(v)))
' "$1"
}
flat "$tmp/r.json" | awk -F'\t' -v rc="$rc" -v id="$id" -v group="$group" -v wall="$wall" -v cpu="$cpu" -v params="$params" \
    -v msg="$(grep -v '^walksim: --push' "$tmp/err" | head -n 1 | sed "s|$tmp/||g" | tr '\t' ' ')" '
  { if (!($1 in j)) j[$1] = $2 }
  function need(k) { if (!(k in j)) { missing = missing (missing == "" ? "" : "/") k } }
  function add(r) { reasons = reasons (reasons == "" ? "" : ",") r }
  END {
    if (rc == 2) { gsub(/[ ,]+/, "_", msg); add("error:refused:" msg) }
    else if (rc == 124) add("error:timeout")
    else if (NR == 0) add("error:no-results(exit " rc ")")
    else if (("-" in j) && j["-"] == "not-json") add("error:results-not-json(exit " rc ")")
    else {
      need("body_touch_ticks"); need("first_touch_body"); need("tilt_max_rad"); need("tilt_limit_rad")
      need("ctrl_fault"); need("walk_end_t_s"); need("damping_t_s"); need("t_rest_s"); need("all_exited")
      need("period_s")
      if (missing != "") add("error:results-lack:" missing)
      else {
        if (j["body_touch_ticks"] + 0 > 0) add("touch:" j["first_touch_body"])
        if (j["tilt_max_rad"] + 0 > j["tilt_limit_rad"] + 0) add("tilt")
        if (j["ctrl_fault"] != "none") add("fault:" j["ctrl_fault"])
        we = j["walk_end_t_s"] + 0; dt = j["damping_t_s"] + 0
        if (we < 0 || dt < we + j["t_rest_s"] - 1.5 * j["period_s"]) add("no-rest")
        if (j["all_exited"] != 1) add("no-end")
        if (group == "climb") {
          if (j["sole_edge_ticks"] + 0 > 0) add("edge")
          if (j["touchdowns_on_tread"] + 0 < j["touchdowns"] + 0) add("tread:" j["touchdowns_on_tread"] "/" j["touchdowns"])
        }
      }
    }
    n = split("closure_m closure_yaw_rad com_rms_m com_err_max_m tilt_max_rad body_touch_ticks ctrl_fault walk_end_t_s damping_t_s", ks, " ")
    out = ""
    for (i = 1; i <= n; i++) out = out "\t" ((ks[i] in j) ? j[ks[i]] : "-")
    first = reasons; sub(/,.*/, "", first)
    printf "%s\t%s\t%s\t%s%s\t%s\t%s\t%s\n", id, group, reasons == "" ? "survived" : first,
           reasons == "" ? "-" : reasons, out, wall, cpu, params
  }'
exit 0
