#!/usr/bin/env bash
# tests/robustness/robustness.sh — the robustness benchmark (make robustness): many in-process
# walks (walksim --inproc) with pushes, model error, imperfect sensors, drives and CAN, and the
# gait across its envelope, side by side on the machine's cores, then the report.
#
#   robustness.sh [--smoke] [--walksim PATH] [--args "WALKSIM OPTIONS"] [--out DIR] [--jobs N]
#                 [--sshlogin LIST] [--only REGEX] [--seeds N] [--impulses "J1 J2 ..."]
#                 [--compare OLD.json] [--no-progress]
#
#   --smoke         a handful of trials (gen_trials.sh --smoke), for make test
#   --walksim PATH  the simulator (default build/walksim)
#   --args OPTS     more walksim options for every trial, to compare controller modes, e.g.
#                   "--stab" or "--no-est" (ROBUST_WALKSIM_ARGS for run_trial.sh)
#   --out DIR       where everything goes (default build/robustness): trials.tsv (one line per
#                   trial), results.tsv (one line per outcome), trials/ID.json (each walk's
#                   results), and report.sh's robustness.json, PNGs and plot data
#   --jobs N        trials at once per machine (default: the number of cores)
#   --sshlogin LIST GNU parallel's --sshlogin: spread the trials over machines, e.g.
#                   ':,8/user@big' (':' is this one). Every machine needs this repository built
#                   at the same path (the trial lines carry their world and step files inline;
#                   only the result lines come back, trials/ then holds this machine's JSON)
#   --only REGEX    just the trials whose id matches (grep -E)
#   --seeds N, --impulses LIST   passed to gen_trials.sh
#   --compare OLD   after the report, compare.sh OLD.json against this run's robustness.json
#   --no-progress   no "trials done of total" on stderr (by default one line rewritten in place
#                   on a terminal, a line every 5 s otherwise: sil/progress.sh, STRIDE_PROGRESS)
# Prints the report's tables and the wall time. Exit status 0 when every trial ran (survived or
# not: the outcome is the measurement), 1 when the pipeline itself failed.
set -u
cd "$(dirname "$0")/../.." || exit 1
here=tests/robustness
walksim=${BUILDDIR:-build}/walksim
out=${BUILDDIR:-build}/robustness
jobs=$(nproc)
smoke="" sshlogin="" only="" compare="" gen=()
while [ $# -gt 0 ]; do
  case "$1" in
    --smoke) smoke=--smoke ;;
    --walksim) walksim=${2:?}; shift ;;
    --args) export ROBUST_WALKSIM_ARGS=${2?}; shift ;;
    --out) out=${2:?}; shift ;;
    --jobs) jobs=${2:?}; shift ;;
    --sshlogin) sshlogin=${2:?}; shift ;;
    --only) only=${2:?}; shift ;;
    --seeds) gen+=(--seeds "${2:?}"); shift ;;
    --impulses) gen+=(--impulses "${2:?}"); shift ;;
    --compare) compare=${2:?}; shift ;;
    --no-progress) export STRIDE_PROGRESS=off ;;
    -h|--help) awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "robustness: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
  shift
done
case "$jobs" in ''|*[!0-9]*|0) echo "robustness: --jobs wants a whole number >= 1" >&2; exit 2 ;; esac
[ -x "$walksim" ] || { echo "robustness: $walksim is not built (make all)" >&2; exit 1; }
command -v parallel >/dev/null || { echo "robustness: GNU parallel is missing (make deps)" >&2; exit 1; }
. sil/progress.sh || exit 1
progress_init || exit 2
walksim=$(cd "$(dirname "$walksim")" && pwd)/$(basename "$walksim")
mkdir -p "$out/trials" || exit 1
out=$(cd "$out" && pwd)
rm -f "$out"/trials/*.json

"$here/gen_trials.sh" $smoke ${gen[@]+"${gen[@]}"} >"$out/trials.tsv" || exit 1
if [ -n "$only" ]; then
  awk -F'\t' -v re="$only" '$1 ~ re' "$out/trials.tsv" >"$out/trials.only"
  [ -s "$out/trials.only" ] || { echo "robustness: no trial id matches '$only'" >&2; exit 1; }
  mv "$out/trials.only" "$out/trials.tsv"
fi
n=$(wc -l <"$out/trials.tsv")
where="$jobs at once on $(uname -n)"
par=(--will-cite --jobs "$jobs" --halt never)
if [ -n "$sshlogin" ]; then
  par=(--will-cite --sshlogin "$sshlogin" --workdir "$PWD" --halt never --env ROBUST_WALKSIM_ARGS)
  [ "$jobs" != "$(nproc)" ] && par+=(--jobs "$jobs")
  where="over --sshlogin $sshlogin"
fi
echo "robustness: $n trials, $where (walksim --inproc ${ROBUST_WALKSIM_ARGS:-}; $out)"
t0=$(date +%s)
: >"$out/results.tsv"
parallel "${par[@]}" "$PWD/$here/run_trial.sh" "$walksim" "$([ -n "$sshlogin" ] && echo - || echo "$out/trials")" {} \
  :::: "$out/trials.tsv" >"$out/results.tsv" &
ppid=$!
# progress: the result lines so far (parallel writes one as each trial ends)
if [ "$PROGRESS_MODE" != off ]; then
  while kill -0 "$ppid" 2>/dev/null; do
    progress_show "robustness: $(wc -l <"$out/results.tsv") of $n trials done, $(($(date +%s) - t0)) s"
    sleep 0.5
  done
fi
wait "$ppid"
prc=$?
t1=$(date +%s)
progress_show "robustness: $(wc -l <"$out/results.tsv") of $n trials done, $((t1 - t0)) s"
progress_end
got=$(wc -l <"$out/results.tsv")
if [ "$prc" -ne 0 ] || [ "$got" -ne "$n" ]; then
  echo "robustness: $got of $n trials reported (parallel exit $prc)" >&2
  exit 1
fi
label="$(git rev-parse --short HEAD 2>/dev/null || echo unknown)$(git diff --quiet HEAD -- 2>/dev/null || echo +changes)${ROBUST_WALKSIM_ARGS:+ walksim $ROBUST_WALKSIM_ARGS} $(date -u +%Y-%m-%dT%H:%MZ)"
"$here/report.sh" "$out/results.tsv" "$out" "$label" || exit 1
echo "robustness: $n trials in $((t1 - t0)) s wall ($where)"
if [ -n "$compare" ]; then
  echo
  "$here/compare.sh" "$compare" "$out/robustness.json" || exit 1
fi
exit 0
