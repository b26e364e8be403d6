# Figure 4: top view of a straight walk. COM path: pieces of hyperbolas in single support
# (solid), straight lines in double support (dotted); footholds as foot rectangles; dashed:
# the axis of symmetry (primary axis) of each support's hyperbola, eqs. (33)-(38).
# gnuplot -e "csv='...'; feet='...'; axes='...'; out='...'" fig4.gp
set terminal pngcairo size 1400,440 font ",12"
set output out
set datafile separator ","
set title "Walking pattern from the 3D-LIPM (cf. Kajita et al. 2002, Fig. 4): top view"
set xlabel "x [m]"
set ylabel "y [m]"
set size ratio -1
set key outside right top
set grid lc rgb "#dddddd"
set yrange [-0.2:0.2]
plot feet using 1:2 with lines lw 1.5 lc rgb "#666666" title "footholds (0.21 x 0.10 m)", \
     axes using 1:2 with lines lw 1 dt 2 lc rgb "#8e44ad" title "axis of symmetry", \
     csv using 2:($13 > 0 ? $3 : NaN) with lines lw 2.5 lc rgb "#c0392b" title "COM, single support", \
     csv using 2:($13 == 0 ? $3 : NaN) with lines lw 2 dt 3 lc rgb "#2c3e50" title "COM, double support", \
     csv using 9:($13 > 0 ? $10 : NaN) with points pt 7 ps 0.6 lc rgb "#27ae60" title "ZMP (support point)"
