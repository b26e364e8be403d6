# Figure 5: x and y position and velocity against time. Top: relative to the current support
# foot (in its yawed frame), as in the paper; bottom: the world frame. Thick: x, thin: y.
# Dotted verticals: support changes.
# gnuplot -e "csv='...'; bounds='...'; out='...'" fig5.gp
set terminal pngcairo size 1400,900 font ",11"
set output out
set datafile separator ","
set multiplot layout 2,2 title "COM motion of the walk (cf. Kajita et al. 2002, Fig. 5): T_s 0.4 s, T_{dbl} 0.1 s"
set grid lc rgb "#dddddd"
set key top left
set xlabel "t [s]"
# support changes as vertical dotted lines from lo to hi (set per panel)
bl = "using 1:(lo):(0):(hi-lo) with vectors nohead dt 3 lc rgb '#999999' notitle"
stats csv using 2 nooutput prefix "X"
stats csv using 3 nooutput prefix "Y"
set ylabel "position [m]"
set title "relative to the support foot"
lo = -0.2; hi = 0.2
set yrange [lo:hi]
plot bounds @bl, \
     csv using 1:30 with lines lw 3 lc rgb "#c0392b" title "x", \
     csv using 1:31 with lines lw 1 lc rgb "#2c3e50" title "y"
set ylabel "velocity [m/s]"
lo = -0.8; hi = 0.8
set yrange [lo:hi]
plot bounds @bl, \
     csv using 1:32 with lines lw 3 lc rgb "#c0392b" title "dx/dt", \
     csv using 1:33 with lines lw 1 lc rgb "#2c3e50" title "dy/dt"
set title "world frame"
set ylabel "position [m]"
lo = (X_min < Y_min ? X_min : Y_min) - 0.1; hi = (X_max > Y_max ? X_max : Y_max) + 0.1
set yrange [lo:hi]
plot bounds @bl, \
     csv using 1:2 with lines lw 3 lc rgb "#c0392b" title "x", \
     csv using 1:3 with lines lw 1 lc rgb "#2c3e50" title "y"
set ylabel "velocity [m/s]"
lo = -0.8; hi = 0.8
set yrange [lo:hi]
plot bounds @bl, \
     csv using 1:5 with lines lw 3 lc rgb "#c0392b" title "dx/dt", \
     csv using 1:6 with lines lw 1 lc rgb "#2c3e50" title "dy/dt"
unset multiplot
