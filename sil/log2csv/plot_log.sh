#!/usr/bin/env bash
# Pictures from a SIL LCM log (make plots-log LOG=...):
#   plot_log.sh LOG2CSV LOG OUTDIR
# writes OUTDIR/csv/*.csv (log2csv) and, with gnuplot (plot_log.gp):
#   OUTDIR/log_top.png     top view: pattern COM, estimated COM, simulated COM and pelvis,
#                          planned and placed footholds
#   OUTDIR/log_xy.png      x and y position and velocity against time
#   OUTDIR/log_joints.png  the 12 joint angles and torques against time
# Channels a log does not have are left out of the pictures (said on stdout).
set -euo pipefail
[ $# -eq 3 ] || { echo "usage: plot_log.sh LOG2CSV LOG OUTDIR" >&2; exit 2; }
l2c=$1 log=$2 out=$3
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$out/csv"
mkdir -p "$out/csv"
if ! "$l2c" "$log" --out "$out/csv"; then
  # a log cut short when its run was stopped still draws: the rows before the damage are kept
  echo "plot_log: log2csv reported a problem (above); drawing what it read"
fi
csv=$out/csv
have() { [ -s "$csv/$1.csv" ] && [ "$(wc -l <"$csv/$1.csv")" -gt 1 ] && echo 1 || echo 0; }
walk=$(have STRIDE_WALK) truth=$(have STRIDE_SIM_TRUTH) joints=$(have STRIDE_JOINTS)
[ "$walk" = 1 ] || echo "plot_log: no STRIDE_WALK in the log: no pattern COM or footholds"
[ "$truth" = 1 ] || echo "plot_log: no STRIDE_SIM_TRUTH in the log: no simulated COM or pelvis"
[ "$joints" = 1 ] || echo "plot_log: no STRIDE_JOINTS in the log: no joint picture"
# every foothold ever planned (or placed): x y leg, each once
footholds() { # prefix: planned | placed
  awk -F, -v p="$1" '
    NR == 1 { for (k = 1; k <= NF; k++) c[$k] = k; next }
    { n = $(c["n_" p]); for (k = 0; k < n && k < 16; k++)
        printf "%.4f,%.4f,%d\n", $(c[p "_m_" k "_0"]), $(c[p "_m_" k "_1"]), $(c[p "_leg_" k]) }' \
    "$csv/STRIDE_WALK.csv" | sort -u
}
: >"$csv/planned.dat"; : >"$csv/placed.dat"
if [ "$walk" = 1 ]; then
  footholds planned >"$csv/planned.dat"
  footholds placed >"$csv/placed.dat"
fi
[ -s "$csv/planned.dat" ] || echo "0,0,-1" >"$csv/planned.dat"   # gnuplot needs a point
[ -s "$csv/placed.dat" ] || echo "0,0,-1" >"$csv/placed.dat"
gnuplot -e "csv='$csv'; out='$out'; walk=$walk; truth=$truth; joints=$joints" "$here/plot_log.gp"
for f in log_top log_xy log_joints; do
  [ -s "$out/$f.png" ] && echo "plot_log: $out/$f.png"
done
