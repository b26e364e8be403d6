#!/usr/bin/env bash
# LCM telemetry of a real SIL run: sil/run circle --lcm-log (walksim and walkctl over vcan,
# natively or in the VM, lcm-logger on that environment's loopback) leaves run.lcmlog; log2csv
# reads it whole; it holds walkctl's joint states for every tick it ran (none dropped by the
# ring), its walk state, timing and CAN statistics, and walksim's ground truth; plot_log.sh
# draws the three pictures from it. Whether the robot walks well is the SIL tests' business;
# this only needs both programs to have run.
set -u
cd "$(dirname "$0")/../.."
B=${BUILDDIR:-build}
out=${LCM_SIL_RESULTS:-$B/test-results/lcm-sil}
name="SIL telemetry"
for f in "$B/walkctl" "$B/walksim" "$B/log2csv"; do
  [ -x "$f" ] || { echo "FAIL: $name: $f is missing (make all first)"; exit 1; }
done
rm -rf "$out"
mkdir -p "$out"
BUILDDIR=$B sil/run circle --lcm-log --no-progress --results "$out" >"$out/sil-run.out" 2>&1
rc=$?
log=$out/run.lcmlog
if [ ! -s "$log" ]; then
  echo "FAIL: $name: no run.lcmlog (sil/run exit $rc: $(tail -3 "$out/sil-run.out" | tr '\n' ' '))"
  exit 1
fi
ticks=$(sed -nE 's/^walkctl: ([0-9]+) ticks.*/\1/p' "$out/walkctl.log" | head -1)
tl=$(grep -E '^walkctl: telemetry:' "$out/walkctl.log")
if "$B/log2csv" "$log" --out "$out/csv" 2>"$out/log2csv.err"; then
  echo "PASS: $name: log2csv reads the whole run.lcmlog ($(tail -1 "$out/log2csv.err"))"
else
  echo "FAIL: $name: log2csv: $(head -1 "$out/log2csv.err")"
fi
rows() { local n; n=$(wc -l <"$out/csv/$1.csv" 2>/dev/null) || n=1; echo $((n - 1)); }
nj=$(rows STRIDE_JOINTS); nw=$(rows STRIDE_WALK); nt=$(rows STRIDE_TIMING); nc=$(rows STRIDE_CAN)
ns=$(rows STRIDE_SIM_TRUTH)
# lcm-logger may lose a few datagrams on a busy machine: 95% of the ticks is asked for
if [ -n "$ticks" ] && [ "$ticks" -gt 1000 ] && [ "$nj" -ge $((ticks * 95 / 100)) ] && [ "$nj" -le "$ticks" ] &&
   [ "$nw" -ge $((ticks / 10 * 95 / 100)) ] && [ "$nt" -ge 1 ] && [ "$nc" -ge 1 ] &&
   [ "$ns" -ge $((ticks * 95 / 100)) ]; then
  echo "PASS: $name: $ticks walkctl ticks -> $nj joint states, $nw walk states, $nt timing, $nc CAN; $ns ground-truth records"
else
  echo "FAIL: $name: ticks '$ticks', joints $nj, walk $nw, timing $nt, can $nc, truth $ns"
fi
if echo "$tl" | grep -qE ' 0 dropped .* 0 publish errors, 0 encode errors'; then
  echo "PASS: $name: walkctl's ring dropped nothing ($tl)"
else
  echo "FAIL: $name: walkctl telemetry: '${tl:-no telemetry line}'"
fi
# the joint states are the controller's: tick numbers strictly increase, nothing is NaN
bad=$(awk -F, 'NR == 1 { for (k = 1; k <= NF; k++) c[$k] = k; next }
  { t = $(c["tick"]); if (NR > 2 && t <= last) print "tick " t " after " last; last = t
    for (k = 1; k <= NF; k++) if ($k ~ /nan|inf/) { print "non-finite in row " NR; break } }' \
  "$out/csv/STRIDE_JOINTS.csv" 2>/dev/null | head -3)
[ -z "$bad" ] && [ "$nj" -gt 0 ] && echo "PASS: $name: joint states in tick order, all finite" \
  || echo "FAIL: $name: joint states: ${bad:-none}"
# the log holds the walk: the simulated pelvis goes round the circle (over 1 m from the start)
# and comes back to within 5 cm of it
walk=$(awk -F, 'NR == 1 { for (k = 1; k <= NF; k++) c[$k] = k; next }
  { x = $(c["pelvis_m_0"]); y = $(c["pelvis_m_1"]); if (NR == 2) { x0 = x; y0 = y }
    d = sqrt((x - x0)^2 + (y - y0)^2); if (d > far) far = d; last = d }
  END { printf "%.3f %.3f", far, last }' "$out/csv/STRIDE_SIM_TRUTH.csv" 2>/dev/null)
if awk -v w="$walk" 'BEGIN { split(w, a, " "); exit !(a[1] > 1.0 && a[2] < 0.05) }'; then
  echo "PASS: $name: the logged circle: pelvis up to ${walk% *} m from the start, ends ${walk#* } m from it"
else
  echo "FAIL: $name: the logged pelvis path (farthest, final distance from the start): '${walk:-none}'"
fi
if sil/log2csv/plot_log.sh "$B/log2csv" "$log" "$out/plots" >"$out/plots.out" 2>&1 &&
   [ -s "$out/plots/log_top.png" ] && [ -s "$out/plots/log_xy.png" ] && [ -s "$out/plots/log_joints.png" ]; then
  echo "PASS: $name: plots from the log ($out/plots/log_{top,xy,joints}.png)"
else
  echo "FAIL: $name: plot_log.sh: $(tail -2 "$out/plots.out" | tr '\n' ' ')"
fi
