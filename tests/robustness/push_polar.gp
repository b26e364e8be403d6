# tests/robustness/push_polar.gp — the largest push impulse the robot survived per direction
# (0 forward, up; 90 left), one curve per gait phase of the walk and one standing.
#   gnuplot -e "dat='push_polar.dat'; out='push_polar.png'" push_polar.gp
# dat (report.sh): a header "dir walk_ds walk_ss20 ... standing", a row per direction in
# degrees, the first again at 360, '?' where a phase has no trial.
if (!exists("dat")) dat = 'build/robustness/push_polar.dat'
if (!exists("out")) out = 'build/robustness/push_polar.png'
set terminal pngcairo size 900,900 font ",11" noenhanced
set output out
set datafile missing '?'
stats dat using 2 nooutput
ncol = STATS_columns
rmax = 0
do for [c=2:ncol] {
  stats dat using c nooutput
  if (STATS_max > rmax) { rmax = STATS_max }
}
set polar
set angles degrees
set theta top ccw
set size square
unset border
unset xtics
unset ytics
set grid polar 45
set rtics axis scale 0.5
set ttics 0, 45 format "%g°"
set key outside right top title "phase"
set title "largest impulse survived (N s over 0.1 s, torso), by push direction\n0° forward, 90° left of the pelvis heading; walking: 3rd step of 6"
set rrange [0:(rmax > 0 ? 1.1 * rmax : 1)]
plot for [c=2:ncol] dat using 1:c with linespoints lw 2 pt 7 ps 1.2 title columnhead(c)
