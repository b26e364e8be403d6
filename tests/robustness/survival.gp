# tests/robustness/survival.gp — survival rate against imperfection level, one panel per
# category (sensor, drive, CAN), a line per kind (each drawn a little to the side). Level 0 is
# the perfect walk.
#   gnuplot -e "dir='build/robustness'; out='survival.png'" survival.gp
# dir holds report.sh's survival_sensor.dat, survival_drive.dat, survival_can.dat: a header
# "level KIND1 KIND2 ...", a row per level 0..4, rates 0..1, '?' where a level has no trial.
if (!exists("dir")) dir = 'build/robustness'
if (!exists("out")) out = dir.'/survival.png'
set terminal pngcairo size 1500,640 font ",11" noenhanced
set output out
set datafile missing '?'
set multiplot layout 1,3 title "survival rate per imperfection level (walk6: 6 steps of 0.15 m)"
set xrange [-0.2:4.2]
set yrange [-0.05:1.1]
set xtics 0, 1, 4
set ytics 0, 0.25, 1
set grid
set xlabel "level (0: perfect)"
set ylabel "survived"
set key below font ",9" maxrows 3
do for [cat in "sensor drive can"] {
  f = dir.'/survival_'.cat.'.dat'
  if (system("test -s '".f."' && echo y") eq "y") {
    stats f using 1 nooutput
    set title cat
    # each kind a little to the side, so that lines on the same rates stay apart
    plot for [c=2:STATS_columns] f using ($1 + 0.06 * (c - 2) - 0.12):c with linespoints lw 2 pt 7 title columnhead(c)
  } else {
    set title cat." (no trials)"
    plot NaN notitle
  }
}
unset multiplot
