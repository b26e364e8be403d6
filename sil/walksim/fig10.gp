# sil/walksim/fig10.gp — the paper's Figure 10 from a walksim run: top view of the pelvis path
# and the footprints where each foot came down (walksim --traj), with the COM and the pattern's
# COM for comparison, and the world file's pushes: an arrow from the pelvis where each push
# started, along its horizontal force, push_scale metres per N s of impulse, labelled in N s.
#   gnuplot -e "traj='traj.csv'; out='fig10.png'; foot_l=0.21; foot_w=0.10" sil/walksim/fig10.gp
if (!exists("traj")) traj = 'build/demo/traj.csv'
if (!exists("out")) out = 'build/demo/fig10.png'
if (!exists("foot_l")) foot_l = 0.21
if (!exists("foot_w")) foot_w = 0.10
if (!exists("title_extra")) title_extra = ''
if (!exists("push_scale")) push_scale = 0.02
set terminal pngcairo size 1000,1000 font ",11"
set output out
# columns by name from the header, empty fields (no pattern yet) as NaN
t = "< awk -F, 'NR > 1 { $1 = $1; for (i = 1; i <= NF; i++) if ($i == \"\") $i = \"NaN\"; print }' OFS=' ' ".traj
# a footprint (closed rectangle, yawed) each time a foot touches down: columns 13,14 / 16,17
# are the soles, 19 / 20 the contacts, 24 / 25 the foot yaws
prints(lc, xc, yc, yc2) = sprintf("< awk -F, -v hl=%g -v hw=%g -v c=%d -v x=%d -v y=%d -v w=%d '\
  NR > 1 { on = ($c == 1); if (on && !was && NR > 2) { cs = cos($w); sn = sin($w); \
    split(\"1 1 -1 -1 1\", a, \" \"); split(\"1 -1 -1 1 1\", b, \" \"); \
    for (k = 1; k <= 5; k++) print $x + a[k]*hl*cs - b[k]*hw*sn, $y + a[k]*hl*sn + b[k]*hw*cs; \
    print \"\" } was = on }' %s", foot_l / 2, foot_w / 2, lc, xc, yc, yc2, traj)
# a push's start: the first row where its impulse (column 29) appears; its force columns 26, 27
# (no push: one zero-length arrow at the origin, drawn as nothing, so that gnuplot has a point)
pushes = sprintf("< awk -F, -v k=%g 'NR > 1 && NF >= 29 { j = $29 + 0; \
  if (j > 0 && j != was) { h = sqrt($26 * $26 + $27 * $27); dx = h > 0 ? k * j * $26 / h : 0; \
    dy = h > 0 ? k * j * $27 / h : 0; printf \"%%s %%s %%g %%g \\\"%%.3g N s\\\"\\n\", $2, $3, dx, dy, j; n++ } \
  was = j } END { if (!n) print \"0 0 0 0 \\\"\\\"\" }' %s", push_scale, traj)
npush = int(system(sprintf("awk -F, 'NR > 1 && NF >= 29 { j = $29 + 0; if (j > 0 && j != was) n++; was = j } \
  END { print n + 0 }' %s", traj)))
push_title = npush > 0 ? sprintf("push (%g m per N s)", push_scale) : ""
set title "stride walksim: pelvis path and footprints (cf. Kajita et al. 2002, Fig. 10)".title_extra
set xlabel "x [m]"; set ylabel "y [m]"
set size ratio -1
set grid
set key outside bottom center horizontal
plot prints(19, 13, 14, 24) with lines lc rgb "#2060c0" lw 1.5 title "left footprints", \
     prints(20, 16, 17, 25) with lines lc rgb "#c03030" lw 1.5 title "right footprints", \
     t using 10:11 with lines lc rgb "#909090" dt 2 lw 1.5 title "pattern COM", \
     t using 7:8 with lines lc rgb "#e08000" lw 1 title "COM (measured)", \
     t using 2:3 with lines lc rgb "black" lw 2 title "pelvis (hip) path", \
     t every ::0::0 using 2:3 with points pt 6 ps 2.5 lc rgb "black" title "start", \
     pushes using 1:2:3:4 with vectors head filled size 0.03,20 lc rgb "#108040" lw 2.5 \
       title push_title, \
     pushes using ($1 + $3):($2 + $4):5 with labels offset 0,1 tc rgb "#108040" notitle
