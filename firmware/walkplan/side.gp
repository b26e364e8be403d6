# Side view of a walk on stairs or a slope (cf. Kajita et al. 2002, Fig. 4, drawn from the
# side): the COM on its constraint planes (solid in single support, dotted in double support),
# the swing foot's path, the soles at their footholds (heel to toe) and the terrain the
# scenario expects (firmware/core/scenario.c).
# gnuplot -e "csv='...'; side='...'; ground='stairs'; out='...'" side.gp   (ground: stairs, slope)
set terminal pngcairo size 1400,560 font ",12"
set output out
set datafile separator ","
set title sprintf("Walking pattern on the %s scenario's terrain: side view (x, z)", ground)
set xlabel "x [m]"
set ylabel "z [m]"
set size ratio -1
set key outside right top
set grid lc rgb "#dddddd"
set samples 2000
tn = tan(10.0 * pi / 180.0)
stairs(x) = x >= 1.375 ? 0.5 : (x >= 0.125 + 0.25 * 4 ? 0.4 : (x >= 0.125 + 0.25 * 3 ? 0.3 : \
            (x >= 0.125 + 0.25 * 2 ? 0.2 : (x >= 0.125 + 0.25 ? 0.1 : 0.0))))
slope(x) = x <= 0.375 ? 0.0 : (x >= 1.625 ? 1.25 * tn : (x - 0.375) * tn)
terrain(x) = ground eq "stairs" ? stairs(x) : (ground eq "slope" ? slope(x) : 0.0)
set xrange [-0.3:2.8]
set yrange [-0.05:1.1]
plot terrain(x) with filledcurves y1=-0.05 lc rgb "#eeeeee" notitle, \
     terrain(x) with lines lw 1.5 lc rgb "#999999" title "terrain", \
     side using 1:2 with lines lw 4 lc rgb "#444444" title "soles at their footholds", \
     csv using 2:($13 > 0 ? $4 : NaN) with lines lw 2.5 lc rgb "#c0392b" title "COM, single support", \
     csv using 2:($13 == 0 ? $4 : NaN) with lines lw 2 dt 3 lc rgb "#2c3e50" title "COM, double support", \
     csv using 23:($22 >= 0 ? $25 : NaN) with lines lw 1.2 lc rgb "#2980b9" title "swing foot (sole centre)"
