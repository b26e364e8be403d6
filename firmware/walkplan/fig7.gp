# Figure 7: the walk on a circle (20 steps, the frame turned pi/10 per step), top view:
# COM path, footholds as foot rectangles, body yaw every 0.25 s.
# gnuplot -e "csv='...'; feet='...'; out='...'" fig7.gp
set terminal pngcairo size 1000,1000 font ",12"
set output out
set datafile separator ","
set title "Walk on a circle (cf. Kajita et al. 2002, Fig. 7): 20 steps of 0.2 m, pi/10 rad each"
set xlabel "x [m]"
set ylabel "y [m]"
set size ratio -1
set key outside bottom center horizontal
set grid lc rgb "#dddddd"
plot feet using 1:2 with lines lw 1.5 lc rgb "#666666" title "footholds", \
     csv using 2:($13 > 0 ? $3 : NaN) with lines lw 2.5 lc rgb "#c0392b" title "COM, single support", \
     csv using 2:($13 == 0 ? $3 : NaN) with lines lw 2 dt 3 lc rgb "#2c3e50" title "COM, double support", \
     csv every 250 using 2:3:(0.06*cos($26)):(0.06*sin($26)) with vectors head filled size 0.015,20 lc rgb "#2980b9" title "body yaw", \
     "< echo '0,0'" using 1:2 with points pt 6 ps 2.5 lw 2 lc rgb "black" title "start and end"
