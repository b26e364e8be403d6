# tests/robustness/scenarios.gp — closure and COM tracking per scenario and gait: two bar
# charts, red where the trial was not survived.
#   gnuplot -e "dat='scenarios.dat'; out='scenarios.png'" scenarios.gp
# dat (report.sh): a row per trial: "name" closure_m com_rms_mm survived(0/1), NaN if unknown.
if (!exists("dat")) dat = 'build/robustness/scenarios.dat'
if (!exists("out")) out = 'build/robustness/scenarios.png'
set terminal pngcairo size 1400,900 font ",11" noenhanced
set output out
set multiplot layout 2,1 title "the default scenarios and the gait envelope (blue survived, red not)"
set style fill solid 0.8 border -1
set boxwidth 0.7 absolute
set offsets 0.5, 0.5, 0, 0
set grid ytics
set xtics rotate by -40 font ",9" nomirror
set yrange [0:*]
colour(ok) = ok > 0.5 ? 0x3060c0 : 0xd03020
set title "closure: pelvis at the end against its start (m; for a walk that does not come back, the distance walked)"
set ylabel "m"
plot dat using 0:2:(colour($4)):xtic(1) with boxes lc rgb variable notitle
set title "COM tracking: RMS of the measured whole-body COM against the pattern's (mm)"
set ylabel "mm"
plot dat using 0:3:(colour($4)):xtic(1) with boxes lc rgb variable notitle
unset multiplot
