# sil/walksim/terrain.gp — a walk over terrain (stairs, ramps) from a walksim run: the side view
# of the pelvis, the COM (measured and the pattern's) and the soles over the ground under the
# pelvis path, with the robot snapshots drawn in side view; then the snapshots in 3D over the
# terrain's boxes, as the paper's Figure 9.
#   walksim --inproc --scenario stairs --traj run.csv --snap run.snap --profile run.ground
#   gnuplot -e "traj='run.csv'; snap='run.snap'; ground='run.ground'; side='side.png'; \
#               view='fig9.png'; name='stairs'" sil/walksim/terrain.gp
if (!exists("traj")) traj = 'build/demo/stairs.csv'
if (!exists("snap")) snap = 'build/demo/stairs.snap'
if (!exists("ground")) ground = 'build/demo/stairs.ground'
if (!exists("side")) side = 'build/demo/stairs_side.png'
if (!exists("view")) view = 'build/demo/stairs_fig9.png'
if (!exists("name")) name = 'stairs'
# the CSV as whitespace columns, empty fields (no pattern yet) as NaN
# the ground under the path, sorted along x (the path may come back)
g = "< awk 'NF == 4 && !/^#/' ".ground." | sort -g -k1,1"
t = "< awk -F, 'NR > 1 { $1 = $1; for (i = 1; i <= NF; i++) if ($i == \"\") $i = \"NaN\"; print }' OFS=' ' ".traj
stats snap nooutput
n = STATS_blocks - 1  # the file ends in a blank pair: one more (empty) block

set terminal pngcairo size 1600,700 font ",11"
set output side
set title sprintf("stride walksim, %s: side view (x forward, z up; m) of the pelvis, COM and soles over the ground", name)
set xlabel "x [m]"; set ylabel "z [m]"
set size ratio -1
set grid
set key outside bottom center horizontal
plot g using 1:4 with filledcurves y=-0.05 lc rgb "#d8d0c0" title "ground under the pelvis path", \
     g using 1:4 with lines lc rgb "#806040" lw 1.5 notitle, \
     ground index 1 using 1:3:4:6 with vectors nohead lc rgb "#a08060" lw 1 title "terrain (side)", \
     for [i=0:n-1] snap index i using 1:3:4:6 with vectors nohead lc rgb "#b0b0c8" lw 1 notitle, \
     t using 2:4 with lines lc rgb "black" lw 2 title "pelvis", \
     t using 7:9 with lines lc rgb "#e08000" lw 1.5 title "COM (measured)", \
     t using 10:12 with lines lc rgb "#2060c0" dt 2 lw 1.5 title "pattern COM", \
     t using 13:15 with points pt 7 ps 0.3 lc rgb "#008000" title "left sole", \
     t using 16:18 with points pt 7 ps 0.3 lc rgb "#a000a0" title "right sole"

set terminal pngcairo size 1400,1000 font ",11"
set output view
unset size
set title sprintf("stride walksim, %s: robot snapshots over the terrain (cf. Kajita et al. 2002, Fig. 9; m)", name)
set xlabel "x [m]"; set ylabel "y [m]"; set zlabel "z [m]"
set view equal xyz
set view 65, 25, 1.6
set xyplane at 0
set key outside right top
splot ground index 1 using 1:2:3:4:5:6 with vectors nohead lc rgb "#806040" lw 1 title "terrain", \
      for [i=0:n-1] snap index i using 1:2:3:4:5:6 with vectors nohead lc i+1 lw 1.5 notitle, \
      t using 2:3:4 with lines lc rgb "#404040" lw 1 title "pelvis", \
      t using 7:8:9 with lines lc rgb "#d00000" lw 1 title "COM", \
      t using 13:14:15 with points pt 7 ps 0.2 lc rgb "#008000" title "left sole", \
      t using 16:17:18 with points pt 7 ps 0.2 lc rgb "#a000a0" title "right sole"
