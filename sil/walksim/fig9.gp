# sil/walksim/fig9.gp — the paper's Figure 9 from a walksim run: robot snapshots (link boxes,
# walksim --snap) over the trajectory of the pelvis, the COM and the feet (walksim --traj).
#   gnuplot -e "snap='run.snap'; traj='run.csv'; out='fig9.png'" sil/walksim/fig9.gp
if (!exists("snap")) snap = 'build/demo/circle.snap'
if (!exists("traj")) traj = 'build/demo/circle.csv'
if (!exists("out")) out = 'build/demo/fig9.png'
set terminal pngcairo size 1400,1000 font ",11"
set output out
# the CSV as whitespace columns, empty fields (no pattern yet) as NaN
t = "< awk -F, 'NR > 1 { $1 = $1; for (i = 1; i <= NF; i++) if ($i == \"\") $i = \"NaN\"; print }' OFS=' ' ".traj
stats snap nooutput
n = STATS_blocks
set title "stride walksim: robot snapshots and trajectories (x forward, y left, z up; m)"
set xlabel "x [m]"; set ylabel "y [m]"; set zlabel "z [m]"
set view equal xyz
set view 55, 35
set xyplane at 0
set grid
set key outside right top
splot for [i=0:n-1] snap index i using 1:2:3:4:5:6 with vectors nohead lc i+1 lw 1.5 notitle, \
      t using 2:3:4 with lines lc rgb "#404040" lw 1 title "pelvis", \
      t using 7:8:9 with lines lc rgb "#d00000" lw 1 title "COM", \
      t using 10:11:(0) with lines lc rgb "#0060d0" dt 2 title "pattern COM (ground)", \
      t using 13:14:15 with points pt 7 ps 0.2 lc rgb "#008000" title "left sole", \
      t using 16:17:18 with points pt 7 ps 0.2 lc rgb "#a000a0" title "right sole"
